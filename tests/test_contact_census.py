"""compute sinter/contacts: counts per pair type, Eq. (12) necks, lens volumes and elastic energy
of hand-placed contacts against hand calculations, on 1 and 2 ranks and across the periodic
boundary; and the state counts of a sintered pair."""
import math

import pytest

from harness import material_table, materials, patch, preamble, run_liggghts

TABLE = material_table()       # types 1 NiAl, 2 Al2O3, 3 wall
E = {t.id: t.values["E"] for t in TABLE.types}
NU = {t.id: t.values["nu"] for t in TABLE.types}
RHO = {t.id: t.values["density"] for t in TABLE.types}

# id: (type, radius, position) - A-B NiAl-NiAl (crosses x = 0, the rank boundary with 2 ranks),
# A-C mixed, D-E Al2O3-Al2O3 across the periodic x boundary, F alone
PARTICLES = {
    1: (1, 2.0e-6, (-3e-6, 0, 0)),
    2: (1, 1.5e-6, (0.45e-6, 0, 0)),
    3: (2, 1.0e-6, (-3e-6, 2.95e-6, 0)),
    4: (2, 1.0e-6, (9.5e-6, 5e-6, 5e-6)),
    5: (2, 1.0e-6, (-8.55e-6, 5e-6, 5e-6)),
    6: (2, 1.0e-6, (0, -6e-6, -6e-6)),
}
BOX = 2e-5
COLUMNS = ["contacts", "sintering", "bonds", "neck", "lens", "energy"]
ROWS = {"11": 1, "12": 2, "13": 3, "22": 4, "23": 5, "33": 6}


def script() -> str:
    atoms = "".join(f"create_atoms {t} single {x} {y} {z} units box\n" for t, _, (x, y, z) in PARTICLES.values())
    sets = "".join(f"set atom {i} diameter {2 * r} density {RHO[t]}\n"
                   for i, (t, r, _) in PARTICLES.items())
    cols = " ".join(f"c_census[{ROWS[p]}][{c + 1}]" for p in ("11", "12", "22") for c in range(6))
    return f"""processors * 1 1
{preamble()}region box block -1e-5 1e-5 -1e-5 1e-5 -1e-5 1e-5 units box volume_limit 1e-20
create_box 3 box
neighbor 5e-7 bin
neigh_modify delay 0
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
{atoms}{sets}fix temp all sinter/temperature start 293.15 hold 1
compute census all sinter/contacts
thermo_style custom step {cols}
thermo_modify format float %.15g
timestep 1e-12
run 0
"""


def expected(i: int, j: int) -> dict:
    """Hand calculation for one compaction contact: Eq. (12) neck, exact lens, Hertz energy."""
    (ti, ri, xi), (tj, rj, xj) = PARTICLES[i], PARTICLES[j]
    dx = [a - b for a, b in zip(xi, xj)]
    dx = [c - BOX * round(c / BOX) for c in dx]           # minimum image
    d = math.sqrt(sum(c * c for c in dx))
    u = ri + rj - d
    rmin, reff = min(ri, rj), ri * rj / (ri + rj)
    h = u
    lens = math.pi * h * h * (d * d + 2 * d * (ri + rj) - 3 * (ri - rj) ** 2) / (12 * d)
    Estar = 1 / ((1 - NU[ti] ** 2) / E[ti] + (1 - NU[tj] ** 2) / E[tj])
    energy = 8 / 15 * Estar * math.sqrt(reff) * u ** 2.5      # integral of Eq. (1)'s 4/3 E* sqrt(R) u^1.5
    return dict(contacts=1, sintering=0, bonds=0, neck=math.sqrt(0.5 * rmin * u) / rmin, lens=lens, energy=energy)


@pytest.mark.parametrize("nprocs", [1, 2])
def test_census_of_hand_placed_contacts(tmp_path, nprocs):
    run = run_liggghts(script(), tmp_path, nprocs=nprocs)
    values = run.thermo[-1].iloc[-1].to_numpy()[1:]
    got = {p: dict(zip(COLUMNS, values[6 * k: 6 * k + 6])) for k, p in enumerate(("11", "12", "22"))}
    for pair, (i, j) in {"11": (1, 2), "12": (1, 3), "22": (4, 5)}.items():
        want = expected(i, j)
        for c in COLUMNS:
            assert got[pair][c] == pytest.approx(want[c], rel=1e-9, abs=1e-300), (pair, c)
    # the lens is a sliver: its volume is small against the spheres, but not zero
    assert 0 < got["11"]["lens"] < 1e-3 * 4 / 3 * math.pi * 1.5e-6 ** 3


def test_census_totals_over_all_pairs(tmp_path):
    """The global vector c_ID[1..6]: sums over the type pairs of the hand calculation, [4] the mean
    a/r_min over all three contacts."""
    s = patch(script(), "thermo_style custom step ", "thermo_style custom step "
                         + " ".join(f"c_census[{c + 1}]" for c in range(6)) + " ")
    values = run_liggghts(s, tmp_path).thermo[-1].iloc[-1].to_numpy()[1:7]
    got = dict(zip(COLUMNS, values))
    want = [expected(i, j) for i, j in ((1, 2), (1, 3), (4, 5))]
    for c in ("contacts", "sintering", "bonds", "lens", "energy"):
        assert got[c] == pytest.approx(sum(w[c] for w in want), rel=1e-9, abs=1e-300), c
    assert got["neck"] == pytest.approx(sum(w["neck"] for w in want) / 3, rel=1e-9)
    assert got["contacts"] == 3


def test_census_counts_a_sintering_contact_and_its_bond(tmp_path):
    """Two NiAl particles above T_act: one contact in the sintering state, then (cooling) a bond."""
    s = patch(script(), "start 293.15 hold 1", "start 1673.15 hold 2e-12 ramp 1600 time 1e-11")
    s = patch(s, "run 0\n", "fix integr all nve/sphere\nrun 1\nrun 5\n")
    run = run_liggghts(s, tmp_path)
    first, last = run.thermo[0].iloc[-1].to_numpy()[1:], run.thermo[-1].iloc[-1].to_numpy()[1:]
    # NiAl-NiAl (row 11) and the mixed pair (T_act 683 degC) sinter; Al2O3-Al2O3 (899 degC) too at 1400 degC
    assert first[0] == 1 and first[1] == 1 and first[2] == 0
    assert last[0] == 1 and last[1] == 0 and last[2] == 1        # cooling: every sintering contact is a bond
    assert first[3] >= 0.01                                       # neck floor (A1) or Eq. (12)


def test_census_needs_the_sinter_model(tmp_path):
    s = patch(script(), "pair_style gran model sinter tangential history", "pair_style gran model hertz tangential history")
    run = run_liggghts(s, tmp_path, expect_fail=True)
    assert any("sinter/contacts" in line and "model sinter" in line for line in run.error_lines()), run.tail()
