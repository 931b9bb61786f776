"""The table of bad LIGGGHTS inputs of tests/test_bad_input.py: each case is a real input of this
plugin with one defect, and the words its one ERROR line must contain. docs/inputs.md lists every
checked input by case id (tests/test_bad_input.py checks that the two agree), and the bounds of
the per-pair constants and process inputs are read here from the C++ headers that define them.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from harness import REPO, header, material_table, preamble
from liggghts_sinter import materials as material_tables
from liggghts_sinter.materials import SINTER_KEYS

SRC = REPO / "src_plugin"


# --- the bounds, as the C++ defines them ----------------------------------------------------------

def input_bounds() -> dict[str, float]:
    """name -> value of every `const double MAX_...` of src_plugin/input_bounds.h"""
    text = (SRC / "input_bounds.h").read_text()
    return {m[1]: float(m[2]) for m in re.finditer(r"const double (MAX_\w+) = ([0-9.eE+-]+);", text)}


@dataclass(frozen=True)
class ConstantSpec:
    name: str
    meaning: str
    lo: float
    hi: float
    lo_open: bool
    is_switch: bool


def pair_constants() -> list[ConstantSpec]:
    """the CONSTANTS table of src_plugin/sinter_pair_constants.h, in its order"""
    text = (SRC / "sinter_pair_constants.h").read_text()
    body = text[text.index("CONSTANTS[N_CONSTANTS] = {"):]
    body = body[:body.index("};")]
    bounds = input_bounds()
    number = lambda s: bounds[s.strip()] if s.strip() in bounds else float(s)
    rows = re.findall(r'\{"(\w+)",\s*"([^"]*)",\s*([^,]+),\s*([^,]+),\s*(true|false),\s*(true|false)\}', body)
    return [ConstantSpec(n, m, number(lo), number(hi), lo_open == "true", sw == "true")
            for n, m, lo, hi, lo_open, sw in rows]


# the include's variable (KEY_11 ...) of each per-pair constant
VARIABLE_OF = {prop: key for key, (prop, *_rest) in SINTER_KEYS.items()}
VARIABLE_OF["sinterNeckFloor"] = "neck_floor"


# --- the inputs the defects are made in -------------------------------------------------------------

def include_text() -> str:
    """the material include of examples/materials/nial_al2o3.toml (as `liggghts-sinter materials` writes it)"""
    return material_tables.include_text(material_table())


def include_values() -> dict[str, str]:
    """variable -> value of the material include (its `variable NAME index VALUE` lines)"""
    return dict(re.findall(r"^variable (\w+) index (\S+)", include_text(), flags=re.M))


def contact_atoms() -> str:
    density = material_table().type("NiAl").values["density"]
    return f"""create_atoms 1 single 0 0 -1.99e-6 units box
create_atoms 2 single 0 0 1.99e-6 units box
set atom * diameter 4e-6 density {density}
"""


def contact_input() -> str:
    """Two touching particles (NiAl, Al2O3) at 1400 degC for one step: the sinter contact law."""
    return header() + include_text() + f"""
pair_style gran model sinter tangential history
pair_coeff * *
{contact_atoms()}fix temp all sinter/temperature start 1673.15 hold 1
fix integr all nve/sphere
timestep 1e-10
run 1
"""


def press_input() -> str:
    """A periodic 3x3x3 lattice under fix sinter/press, at 20 degC with expansion: the process fixes."""
    a = 4e-6
    t = material_table()
    rho = " ".join(f"{t.type(n).values['density']:g}" for n in ("NiAl", "Al2O3"))
    alpha = " ".join(f"{t.type(n).values['expansion']:g}" for n in ("NiAl", "Al2O3"))
    return preamble() + f"""lattice sc {a} origin 0.5 0.5 0.5
region box block 0 {3 * a} 0 {3 * a} 0 {3 * a} units box
create_box 3 box
create_atoms 1 box
group al2o3 id > 20
set group al2o3 type 2
set type 1 diameter 3.8e-6 density {rho.split()[0]}
set type 2 diameter 3.8e-6 density {rho.split()[1]}
neighbor 2e-7 bin
neigh_modify delay 0
""" + include_text() + f"""
pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start 293.15 hold 1 expansion {alpha} 0 reference 293.15
fix press all sinter/press start 0 ramp 1e6 time 1e-6 rate_max 1e3
fix integr all nve/sphere
timestep 1e-10
run 1
"""


def restart_writer(model: str) -> str:
    """contact_input() with another pair style, writing restart.bin after its step"""
    return contact_input().replace("pair_style gran model sinter tangential history", model) + \
        "write_restart restart.bin\n"


def restart_reader() -> str:
    """the sinter model continuing from restart.bin"""
    return """atom_modify map array
newton off
communicate single vel yes
read_restart restart.bin
neighbor 5e-7 bin
neigh_modify delay 0
""" + include_text() + """
pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start 1673.15 hold 1
fix integr all nve/sphere
timestep 1e-10
run 1
"""


@dataclass(frozen=True)
class Case:
    id: str
    base: str                        # "contact", "press" or "restart"
    edits: tuple = ()                # (old, new) text replacements, each must apply
    words: tuple = ()                # in the one ERROR line
    nprocs: int = 1
    variables: dict = field(default_factory=dict)
    files: dict = field(default_factory=dict)    # written into the run folder first
    writer: str = ""                 # restart: the pair_style line of the run that writes it
    keep: float = 1.0                # restart: the share of restart.bin kept (< 1: a file cut short)

    def script(self) -> str:
        text = {"contact": contact_input, "press": press_input, "restart": restart_reader}[self.base]()
        for old, new in self.edits:
            assert old in text, f"case {self.id}: {old!r} not in the {self.base} input"
            text = text.replace(old, new, 1)
        return text


PRESS = "fix press all sinter/press start 0 ramp 1e6 time 1e-6 rate_max 1e3"
TEMP = "fix temp all sinter/temperature start 293.15 hold 1"
NAN_VELOCITY_DATA = """two particles, one with a non-finite velocity

2 atoms
3 atom types
-1e-5 1e-5 xlo xhi
-1e-5 1e-5 ylo yhi
-1e-5 1e-5 zlo zhi

Atoms

1 1 4e-6 5910 0 0 -1.99e-6
2 2 4e-6 3970 0 0 1.99e-6

Velocities

1 0 0 nan 0 0 0
2 0 0 0 0 0 0
"""
NEW_BOX = "region box block -1e-05 1e-05 -1e-05 1e-05 -1e-05 1e-05 units box\ncreate_box 3 box\n"


def _fixed_cases() -> list[Case]:
    return [
        # settings LIGGGHTS requires of a history pair style
        Case("newton-on", "contact", (("newton off", "newton on"),), ("newton pair off",)),
        Case("ghost-velocity-off", "contact", (("communicate single vel yes", "communicate single vel no"),),
             ("ghost atoms store velocity",)),
        # fix sinter/press
        Case("press-duration-0", "press", ((PRESS, PRESS.replace("time 1e-6", "time 0")),),
             ("sinter/press", "time must increase", "duration 0 s is not > 0")),
        Case("press-hold-negative", "press", ((PRESS, PRESS.replace("time 1e-6", "time 1e-6 hold -1e-6")),),
             ("sinter/press", "hold", "duration -1e-06 s is not > 0")),
        Case("press-integral-0", "press", ((PRESS, PRESS + " integral 0"),), ("integral must be > 0, got 0",)),
        Case("press-integral-negative", "press", ((PRESS, PRESS + " integral -2"),), ("integral must be > 0, got -2",)),
        Case("press-lateral-unknown", "press", ((PRESS, PRESS + " lateral fixed"),),
             ("lateral must be rigid, open or free", "'fixed'")),
        Case("press-group-not-all", "press", ((PRESS, PRESS.replace("press all", "press al2o3")),),
             ("fix sinter/press must use group all",)),
        Case("press-triclinic-box", "press", (("region box block", "region box prism"),
                                              ("units box\ncreate_box", "0 0 0 units box\ncreate_box")),
             ("fix sinter/press needs an orthogonal box",)),
        Case("press-pressure-above-bound", "press", ((PRESS, PRESS.replace("ramp 1e6", "ramp 2e10")),),
             ("sinter/press", "pressure must be <= 1e+10 Pa, got 2e+10 Pa")),
        # the neighbour skin: no `neighbor` command leaves LIGGGHTS' SI default of 1 mm
        Case("neighbor-skin-default", "contact", (("neighbor 5e-07 bin\n", ""),),
             ("neighbor skin 0.001 m is more than 5 diameters of the largest particle", "neighbor SKIN bin")),
        # fix sinter/restart_forces
        Case("restart-forces-arguments", "press", ((PRESS, PRESS + "\nfix rf all sinter/restart_forces 1"),),
             ("fix sinter/restart_forces takes no arguments",)),
        Case("restart-forces-group-not-all", "press", ((PRESS, PRESS + "\nfix rf al2o3 sinter/restart_forces"),),
             ("fix sinter/restart_forces must be defined for group all",)),
        Case("restart-forces-before-a-force-fix", "press",
             ((PRESS, PRESS + "\nfix rf all sinter/restart_forces\nfix grav all gravity 9.81 vector 0 0 -1"),),
             ("fix sinter/restart_forces must be defined after fix grav (gravity)",)),
        # fix sinter/temperature
        Case("temperature-above-bound", "press", ((TEMP, TEMP.replace("hold 1", "ramp 6000 time 1")),),
             ("sinter/temperature", "temperature must be <= 5000 K, got 6000 K")),
        Case("temperature-process-units-above-bound", "press",
             ((TEMP, "fix temp all sinter/temperature units process start 20 ramp 4900 rate 20"),),
             ("sinter/temperature", "temperature must be <= 5000 K, got 5173.15 K")),
        Case("reference-above-bound", "press", (("reference 293.15", "reference 6000"),),
             ("reference temperature must be > 0 K and <= 5000 K, got 6000 K",)),
        # numerical safety of a contact (A41): one rank sees it, every rank ends
        Case("time-step-beyond-stability", "contact", (("timestep 1e-10", "timestep 1e-7"),),
             ("particles 1 (type 1) and 2 (type 2)", "state compaction", "step 0, stage 1", "stability limit", "A41")),
        Case("time-step-beyond-stability-2-ranks", "contact", (("timestep 1e-10", "timestep 1e-7"),),
             ("particles 1 (type 1) and 2 (type 2)", "stability limit"), nprocs=2),
        Case("non-finite-velocity", "contact",
             ((NEW_BOX, "read_data two.data\n"), (contact_atoms(), "")),
             ("particles 1 (type 1) and 2 (type 2)", "the normal force is nan N"),
             files={"two.data": NAN_VELOCITY_DATA}),
        # restarts of another contact model or history layout
        Case("restart-other-model", "restart", words=("different contact history model",),
             writer="pair_style gran model hertz tangential history"),
        Case("restart-other-history-layout", "restart", words=("different contact history model",),
             writer="pair_style gran model sinter tangential no_history"),
        # a restart file cut short (a run killed while writing it): one ERROR, no endless unpacking
        # of stale memory (cmake/patches/0006)
        Case("restart-cut-short", "restart", words=("Unexpected end of restart file", "cut short"),
             writer="pair_style gran model sinter tangential history", keep=0.5),
        Case("restart-cut-short-2-ranks", "restart", words=("Unexpected end of restart file",), nprocs=2,
             writer="pair_style gran model sinter tangential history", keep=0.9),
    ]


def _constant_cases() -> list[Case]:
    """every per-pair constant: an asymmetric matrix, and a value above its upper bound"""
    values = include_values()
    cases = []
    for c in pair_constants():
        var = VARIABLE_OF[c.name]
        v12 = values[var if var == "neck_floor" else f"{var}_12"]
        other = 1.0 - float(v12) if c.is_switch else 1.01 * float(v12)
        # the first row's second entry (1-2) differs from the second row's first (2-1)
        pattern = re.compile(rf"(property/global {c.name} peratomtypepair 3 &\n    \S+ )(\S+)")
        line = pattern.search(include_text())
        assert line, c.name
        cases.append(Case(f"asymmetric-{c.name}", "contact", ((line.group(0), line.group(1) + f"{other:g}"),),
                          ("symmetric", c.name)))
        if not c.is_switch:
            name = var if var == "neck_floor" else f"{var}_11"
            cases.append(Case(f"above-bound-{c.name}", "contact", words=(c.name, "type pair 1-1", f"<= {c.hi:g}"),
                              variables={name: f"{c.hi * 1.5:g}"}))
    return cases


CASES = _fixed_cases() + _constant_cases()
