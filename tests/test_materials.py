"""Material tables (examples/materials/*.toml, liggghts_sinter.materials): the include written
from a table against an independent hand list of the paper's Table 2/3 values and the declared
assumptions; every malformed table gives one ERROR line naming file, section and key; the
include runs in LIGGGHTS with its -var overrides; the alumina system sinters as the reference
equations say."""
import math
import os
import re
import subprocess
import sys

import pytest

import reference_two_particle as ref
from harness import MATERIALS, REPO, header, material_include, material_table, patch, run_liggghts
from two_particle import TwoParticle

NIAL_TABLE = MATERIALS / "nial_al2o3.toml"
# the CLI of this repository's package, whatever copy pip has installed
CLI_ENV = dict(os.environ, PYTHONPATH=os.pathsep.join([str(REPO / "postproc" / "src"), os.environ.get("PYTHONPATH", "")]))

# --- hand list: Nosewicz et al., Materials 2019, Table 2 (like pairs), Table 3 (mixed pair),
# docs/assumptions.md for what the paper does not give. Types 1 NiAl, 2 Al2O3, 3 wall.
HAND_TYPES = {                       # E [Pa], nu, density [kg/m^3], expansion [1/K]
    "youngsModulus": [183e9, 404e9, 200e9],                 # Table 2; wall A7
    "poissonsRatio": [0.34, 0.232, 0.3],                    # Table 2; wall A7
}
HAND_DENSITY = [5910, 3970, 7850]                           # Table 2; wall A23 (steel)
HAND_EXPANSION = [11.5e-6, 7.4e-6, 0.0]                     # Table 2; walls do not expand
HAND_PAIRS = {                       # (11, 12, 22); every wall pair repeats 11 (A23)
    "sinterAtomicVolume": (1.20e-29, 9.01e-30, 8.47e-30),  # Table 2, Table 3
    "sinterDiffusionPrefactor": (2.55e-5, 3e-2, 9.751),
    "sinterActivationEnthalpy": (185e3, 280e3, 389e3),      # kJ/mol x 1e3
    "sinterBoundaryWidth": (0.5e-9, 0.5e-9, 0.5e-9),
    "sinterSurfaceEnergy": (1.57, 1.425, 1.28),             # mixed: A2
    "sinterDihedralAngle": (147, 137, 127),                 # mixed: A3
    "sinterActivationTemperature": (683 + 273.15, 683 + 273.15, 899 + 273.15),   # Sec. 3.3, A6
    "sinterDrivingForce": (1, 0, 1),                        # Sec. 3.2
}
HAND_CONTACT = {"coefficientRestitution": (0.5, 0.5), "coefficientFriction": (0.3, 0.1)}   # (pp, pw): A4, A5
HAND_NECK_FLOOR = 0.01                                      # A1


def expand_include(text: str, overrides: dict | None = None) -> tuple[dict, dict]:
    """Read an include as LIGGGHTS would for these commands: index variables (the first
    definition wins: -var overrides come first), ${NAME} substitution outside quotes, '&'
    continuation. Returns ({property: values of fix property/global}, {variable: text})."""
    variables = dict(overrides or {})
    fixes, line = {}, ""
    for raw in text.splitlines():
        code, quoted = "", False
        for ch in raw:                       # a comment starts at '#' outside quotes
            if ch == '"':
                quoted = not quoted
            if ch == "#" and not quoted:
                break
            code += ch
        if code.rstrip().endswith("&"):
            line += code.rstrip()[:-1] + " "
            continue
        line += code
        if not line.strip():
            line = ""
            continue
        words = re.sub(r"\$\{(\w+)\}", lambda m: variables[m[1]], line).split()
        line = ""
        if words[:1] == ["variable"]:
            value = " ".join(words[3:]).strip('"')
            if words[2] == "index":
                variables.setdefault(words[1], value)
            else:
                variables[words[1]] = value
        elif words[:1] == ["fix"] and words[3] == "property/global":
            fixes[words[4]] = [float(x) for x in words[6 + (words[5] == "peratomtypepair"):]]
    return fixes, variables


def hand_matrix(v11, v12, v22):
    return [v11, v12, v11, v12, v22, v11, v11, v11, v11]


def include_of(tmp_path, toml_text: str | None = None, name: str = "t"):
    """Run `liggghts-sinter materials` on a table text (default: nial_al2o3.toml)."""
    src = tmp_path / f"{name}.toml"
    src.write_text(toml_text if toml_text is not None else NIAL_TABLE.read_text())
    out = tmp_path / f"{name}.in"
    res = subprocess.run([sys.executable, "-m", "liggghts_sinter", "materials", str(src), "--out", str(out)],
                         capture_output=True, text=True, timeout=60, env=CLI_ENV)
    return res, src, out


def test_include_equals_the_hand_list(tmp_path):
    res, _, out = include_of(tmp_path)
    assert res.returncode == 0, res.stderr
    fixes, variables = expand_include(out.read_text())
    for prop, values in HAND_TYPES.items():
        assert fixes[prop] == pytest.approx(values, rel=1e-15), prop
    for prop, values in HAND_PAIRS.items():
        assert fixes[prop] == pytest.approx(hand_matrix(*values), rel=1e-15), prop
    pp_e, pw_e = HAND_CONTACT["coefficientRestitution"]
    assert fixes["coefficientRestitution"] == [pp_e] * 9
    pp, pw = HAND_CONTACT["coefficientFriction"]
    assert fixes["coefficientFriction"] == [pp, pp, pw, pp, pp, pw, pw, pw, pw]
    assert fixes["sinterNeckFloor"] == [HAND_NECK_FLOOR] * 9
    assert sorted(fixes) == sorted([*HAND_TYPES, *HAND_PAIRS, *HAND_CONTACT, "sinterNeckFloor"])
    # the script variables
    assert variables["mat_ntypes"] == "3"
    assert [float(x) for x in variables["mat_density"].split()] == HAND_DENSITY
    assert [float(x) for x in variables["mat_expansion"].split()] == pytest.approx(HAND_EXPANSION, rel=1e-15)
    assert [variables[f"mat_name_{i}"] for i in (1, 2, 3)] == ["NiAl", "Al2O3", "wall"]
    # no time scale in the include (the fixes scale D0gb)
    assert "time_scale" not in out.read_text()


def test_effective_modulus_eq2_by_hand():
    """Ē = 1 / ((1 - nu_i^2)/E_i + (1 - nu_j^2)/E_j), Eq. (2), for each pair (A10 values)."""
    table = material_table()
    e_like = {n: E / (2 * (1 - nu ** 2)) for n, E, nu in (("NiAl", 183e9, 0.34), ("Al2O3", 404e9, 0.232))}
    mixed = 1 / ((1 - 0.34 ** 2) / 183e9 + (1 - 0.232 ** 2) / 404e9)
    assert table.effective_modulus("NiAl", "NiAl") == pytest.approx(e_like["NiAl"], rel=1e-12)
    assert table.effective_modulus("Al2O3", "Al2O3") == pytest.approx(e_like["Al2O3"], rel=1e-12)
    assert table.effective_modulus("NiAl", "Al2O3") == pytest.approx(mixed, rel=1e-12)
    assert (e_like["NiAl"], e_like["Al2O3"], mixed) == pytest.approx((103.5e9, 213.5e9, 139.4e9), rel=1e-3)


def test_mixing_rule_fills_left_out_keys(tmp_path):
    """Without gamma and psi, the mixed pair takes the arithmetic mean of the like pairs (A22):
    the values A2 and A3 declare; with mixing = "none" it is an error."""
    text = NIAL_TABLE.read_text()
    text = re.sub(r"\ngamma = 1.425[^\n]*", "", text)
    text = re.sub(r"\npsi = 137.0[^\n]*", "", text)
    res, _, out = include_of(tmp_path, text)
    assert res.returncode == 0, res.stderr
    fixes, _ = expand_include(out.read_text())
    assert fixes["sinterSurfaceEnergy"][1] == pytest.approx((1.57 + 1.28) / 2, rel=1e-15)
    assert fixes["sinterDihedralAngle"][1] == pytest.approx((147 + 127) / 2, rel=1e-15)
    res, src, _ = include_of(tmp_path, patch(text, 'mixing = "arithmetic"', 'mixing = "none"'), "none")
    assert res.returncode == 2
    assert res.stderr.startswith(f"ERROR: {src}: [pairs.NiAl-Al2O3] missing key 'gamma'")


def _edit(pattern, replacement, count=1):
    def apply(text):
        new = re.sub(pattern, replacement, text, count=count, flags=re.M)
        assert new != text, pattern
        return new
    return apply


@pytest.mark.parametrize("edit,words", [
    (_edit(r"^psi = 127.0.*\n", ""), ["[types.Al2O3]", "missing key 'psi'", "dihedral angle"]),
    (_edit(r"^nu = 0.34", "nuu = 0.34"), ["[types.NiAl]", "unknown key 'nuu'"]),
    (_edit(r"^\[pairs.NiAl-Al2O3\]", "[pairs.NiAl-ZrO2]"), ["[pairs.NiAl-ZrO2]", "unknown type 'ZrO2'"]),
    (_edit(r"^D0 = 2.55e-5", "D0 = -2.55e-5"), ["[types.NiAl]", "D0 = -2.55e-05", "outside (0, 1e+12] m^2/s"]),
    (_edit(r"^psi = 147.0", "psi = 190.0"), ["[types.NiAl]", "psi", "(0, 180]"]),
    (_edit(r"^restitution = 0.5", "restitution = 0"), ["[contact]", "restitution", "(0, 1]"]),
    (_edit(r"^drive = 0", "drive = 0.5"), ["[pairs.NiAl-Al2O3]", "drive", "0 or 1"]),
    (lambda t: t + "\n[pairs.Al2O3-NiAl]\nD0 = 1e-2\n",
     ["[pairs.Al2O3-NiAl]", "[pairs.NiAl-Al2O3]", "asymmetric", "D0"]),
    (_edit(r"^E = 183e9", 'E = "183e9"'), ["[types.NiAl]", "E = '183e9'", "not a number"]),
    (_edit(r"^id = 2", "id = 4"), ["[types]", "ids must be 1..3"]),
    (_edit(r"^mixing = .*", 'mixing = "geometric"'), ["[sintering]", "mixing", "'arithmetic' or 'none'"]),
    (_edit(r"^wall_friction = .*\n", ""), ["[contact]", "missing key 'wall_friction'"]),
    (_edit(r"^kind = \"wall\"", 'kind = "die"'), ["[types.wall]", "kind"]),
    (_edit(r"^\[contact\]", "[contacts]"), ["unknown section [contacts]"]),
    (_edit(r"^id = 1", "id = 1\nid = 2"), ["not valid TOML"]),
], ids=["missing-key", "misspelt-key", "unknown-pair-type", "negative", "angle-range", "restitution-range",
        "drive-range", "asymmetric-pair", "non-numeric", "type-ids", "mixing-rule", "missing-contact-key",
        "wall-kind", "unknown-section", "bad-toml"])
def test_malformed_table_gives_one_error_line(tmp_path, edit, words):
    res, src, out = include_of(tmp_path, edit(NIAL_TABLE.read_text()))
    assert res.returncode == 2
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"ERROR: {src}: "), res.stderr
    for w in words:
        assert w in lines[0], f"{w!r} not in {lines[0]!r}"
    assert not out.exists() and res.stdout == ""


@pytest.mark.parametrize("section,ref,words", [
    ("types.Al2O3", "missing.toml", ["cannot read", "missing.toml"]),
    ("types.Al2O3", "alumina.toml", ["no cycles"]),
    ("types.ZrO2", "nial_al2o3.toml", ["has no [types.ZrO2]"]),
])
def test_bad_from_reference(tmp_path, section, ref, words):
    """`from = FILE` takes the keys a section leaves out from another table; a file that is
    missing, refers back, or lacks the section is one ERROR line naming this file and section."""
    (tmp_path / "nial_al2o3.toml").write_text(NIAL_TABLE.read_text())
    text = patch((MATERIALS / "alumina.toml").read_text(),
        '[types.Al2O3]\nfrom = "nial_al2o3.toml"', f'[{section}]\nfrom = "{ref}"')
    res, src, out = include_of(tmp_path, text, "alumina")
    lines = res.stderr.splitlines()
    assert res.returncode == 2 and len(lines) == 1, res.stderr
    assert lines[0].startswith(f"ERROR: {src}: [{section}] from = '{ref}': ")
    for w in words:
        assert w in lines[0], f"{w!r} not in {lines[0]!r}"


def test_missing_table_file(tmp_path):
    res = subprocess.run([sys.executable, "-m", "liggghts_sinter", "materials", str(tmp_path / "nope.toml"),
                          "--out", str(tmp_path / "x.in")], capture_output=True, text=True, timeout=60, env=CLI_ENV)
    assert res.returncode == 2 and res.stderr.startswith("ERROR:") and "nope.toml" in res.stderr
    assert len(res.stderr.splitlines()) == 1


# --- in LIGGGHTS ---------------------------------------------------------------------------------

PRINT = """pair_style gran model sinter tangential history
pair_coeff * *
create_atoms 1 single 0 0 -1.99e-6 units box
create_atoms {t2} single 0 0 1.99e-6 units box
variable rho_first index ${{mat_density}}
set atom * diameter 4e-6 density $(v_rho_first*1e10)
fix temp all sinter/temperature start 1673.15 hold 1 expansion ${{mat_expansion}}
compute dens all sinter/density temp density ${{mat_density}}
thermo_style custom step c_dens[2]
thermo_modify format float %.15g
fix integr all nve/sphere
timestep 1e-10
run 1
print "MAT ${{mat_ntypes}} | ${{mat_density}} | ${{mat_expansion}} | ${{mat_name_1}} | ${{D0_12}} | ${{E_NiAl}}"
"""


def test_include_runs_in_liggghts_with_overrides(tmp_path):
    """The variables the cycle uses, as LIGGGHTS sees them, and -var overrides of a pair constant,
    a per-type constant and the density list (the theoretical density follows it, Eq. 16)."""
    script = header() + material_include().read_text() + PRINT.format(t2=2)
    run = run_liggghts(script, tmp_path / "plain")
    line = next(l for l in run.stdout.splitlines() if l.startswith("MAT "))
    assert line == "MAT 3 | 5910 3970 7850 | 1.15e-5 7.4e-6 0 | NiAl | 0.03 | 1.83e11"
    # one NiAl and one Al2O3 particle of equal volume: rho_theo = (5910 + 3970) / 2 at room T
    rho_theo_plain = run.thermo[-1]["dens[2]"].iloc[-1]
    over = run_liggghts(script, tmp_path / "over", variables={"D0_12": "1e-2", "E_NiAl": "150e9",
                                                             "mat_density": "6000 3970 7850"})
    line = next(l for l in over.stdout.splitlines() if l.startswith("MAT "))
    assert "| 6000 3970 7850 |" in line and line.endswith("| 1e-2 | 150e9")
    g1, g2 = 1 + 11.5e-6 * 1380, 1 + 7.4e-6 * 1380                # 1673.15 K against 293.15 K
    assert rho_theo_plain == pytest.approx(0.5 * 5910 / g1 ** 3 + 0.5 * 3970 / g2 ** 3, rel=1e-12)
    assert over.thermo[-1]["dens[2]"].iloc[-1] == pytest.approx(0.5 * 6000 / g1 ** 3 + 0.5 * 3970 / g2 ** 3, rel=1e-12)


def test_alumina_is_one_new_file(tmp_path):
    """examples/materials/alumina.toml: two atom types, the Table 2 Al2O3 values of the composite's
    table (A24, taken from it with `from`, typed once), and a LIGGGHTS run with it."""
    alumina, composite = material_table("alumina"), material_table()
    assert [t.name for t in alumina.types] == ["Al2O3", "wall"] and alumina.type("wall").is_wall
    assert alumina.type("Al2O3").values == composite.type("Al2O3").values
    assert alumina.type("wall").values == composite.type("wall").values and alumina.contact == composite.contact
    assert alumina.mixing == "none" and alumina.neck_floor == composite.neck_floor
    assert "9.751" not in (MATERIALS / "alumina.toml").read_text()      # typed once, in nial_al2o3.toml
    fixes, variables = expand_include(material_include("alumina").read_text())
    assert fixes["sinterDiffusionPrefactor"] == [9.751] * 4 and fixes["sinterDihedralAngle"] == [127.0] * 4
    assert fixes["coefficientFriction"] == [0.3, 0.1, 0.1, 0.1]
    assert variables["mat_ntypes"] == "2" and variables["mat_density"] == "3970 7850"
    run = run_liggghts(header(ntypes=2) + material_include("alumina").read_text()
                       + patch(PRINT.format(t2=1), " | ${D0_12} | ${E_NiAl}", " | ${D0_11} | ${E_Al2O3}"),
                       tmp_path)
    line = next(l for l in run.stdout.splitlines() if l.startswith("MAT "))
    assert line == "MAT 2 | 3970 7850 | 7.4e-6 0 | Al2O3 | 9.751 | 4.04e11"


@pytest.mark.slow
def test_alumina_pair_sinters_as_eq_4_to_14(tmp_path):
    """Two Al2O3 particles of the alumina system under load at 1400 degC against the scipy
    integration of Eq. (4)-(14) with the table's constants (D0gb x 1e5: time scaling, A9)."""
    table = material_table("alumina")
    scale = 1e5
    tp = TwoParticle(system="alumina", density=table.type("Al2O3").values["density"] * 1e10, load=1e-4,
                     dt=1e-6, steps=60000, every=50)
    h = tp.run(tmp_path, variables={"D0_11": table.pair("D0", 1, 1) * scale})
    m1, m2 = h.mass1.iloc[0], h.mass2.iloc[0]
    sol, t_switch, a_max = ref.integrate(ref.table_pair(table, 1, 1), 1673.15, tp.r1, tp.r2, m1, m2, tp.u0,
                                         tp.steps * tp.dt, load=tp.load, D0_scale=scale)
    sint = h[(h.state == 1) & (h.time > 0)]
    assert len(sint) > 20
    y = sol.sol(sint.time.to_numpy())
    assert max(abs(sint.neck.to_numpy() / y[3] - 1)) <= 0.01
    assert max(abs(sint.u.to_numpy() / y[0] - 1)) <= 0.01
    assert sint.neck.iloc[-1] > 2 * sint.neck.iloc[0], "the neck hardly grew: the test would not see a wrong law"
    assert a_max == pytest.approx(min(tp.r1, tp.r2) * math.sin(math.radians(127) / 2), rel=1e-12)


def test_generator_takes_the_alumina_table(tmp_path):
    """`liggghts-sinter generate --materials alumina.toml`: an Al2O3 powder (Table 1 sizes of the
    phase of that name) in a data file with the table's two atom types and its density."""
    out = tmp_path / "spec"
    res = subprocess.run([sys.executable, "-m", "liggghts_sinter", "generate", "--out", str(out), "--materials",
                          str(MATERIALS / "alumina.toml"), "--scale", "0.05", "--no-compact"],
                         capture_output=True, text=True, timeout=300, env=CLI_ENV)
    assert res.returncode == 0, res.stderr
    lines = (out / "loose.data").read_text().splitlines()
    assert "2 atom types" in lines
    atoms = [line.split() for line in lines[lines.index("Atoms") + 2:] if line.strip()]
    assert len(atoms) == round(0.05 * 3201)                   # Table 1: 3201 Al2O3 particles
    assert {a[1] for a in atoms} == {"1"} and {float(a[3]) for a in atoms} == {3970.0}


def test_include_names_its_particle_types_for_the_postprocessing(tmp_path):
    """The include's mat_name_K and mat_particle_types lines give the report its phase names, walls
    left out; an include written before mat_particle_types existed is read from its header line."""
    from liggghts_sinter.materials import PARTICLE_TYPES_VARIABLE, include_phase_names
    for name, want in (("nial_al2o3", {1: "NiAl", 2: "Al2O3"}), ("alumina", {1: "Al2O3"})):
        path = material_include(name)
        assert include_phase_names(path) == want
        text = path.read_text()
        assert sum(PARTICLE_TYPES_VARIABLE in line for line in text.splitlines()) == 1
        old = tmp_path / f"{name}_old.in"
        old.write_text("".join(l for l in text.splitlines(True) if PARTICLE_TYPES_VARIABLE not in l))
        assert include_phase_names(old) == want
    other = tmp_path / "other.in"
    other.write_text("variable E index 1e9\n")
    with pytest.raises(ValueError, match="no particle types"):
        include_phase_names(other)
