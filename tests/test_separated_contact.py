"""A bonded pair pulled beyond the bond range and pushed back before any neighbour rebuild starts
again as a new compaction contact (A40): LIGGGHTS keeps the history of a pair in the neighbour list
until the next rebuild, so without the reset the old bond revived (main before this check did)."""
import math

import numpy as np

from harness import header, material_table, materials, run_liggghts
from liggghts_sinter.contact_layout import BOND_RANGE_FACTOR, STATE_CODES
from liggghts_sinter.pair_history import CONTACT_COLUMNS
from liggghts_sinter.readers import read_dump_local

R = 2e-6                    # both NiAl particles [m]
U0 = 4e-9                   # overlap while bonding [m]
AMPLITUDE = 3e-7            # the pull: particle 2 moves out by up to this (z), and back
PERIOD = 0.02               # [s] of the wiggle
DT = 1e-5
BOND_STEPS = 300            # hot 0.001 s, cooling 0.001 s: the contact is bonded (A13), then cold
WIGGLE_STEPS = 1500
# the columns read here: ids .. u_ref (the slots before it do not change with the step slot, so the
# same test runs on a build without it, where it fails: the bond revives)
COLUMNS = CONTACT_COLUMNS[:CONTACT_COLUMNS.index("u_ref") + 1]


def script() -> str:
    d = 2 * R - U0
    density = material_table().type("NiAl").values["density"] * 1e10      # mass scaling (A9)
    cols = " ".join(f"c_cpgl[{k}]" for k in range(1, len(COLUMNS) + 1))
    # skin 1 um: the pair stays in the neighbour list at 4.3 um; no rebuild in the second run
    return header(skin=1e-6) + materials() + f"""pair_style gran model sinter tangential history
pair_coeff * *
create_atoms 1 single 0 0 {-d / 2} units box
create_atoms 1 single 0 0 {d / 2} units box
set atom * diameter {2 * R} density {density}
group g2 id 2
fix temp all sinter/temperature start 1673.15 hold 0.001 ramp 900 time 0.001 hold 1
timestep {DT}
compute cpgl all pair/gran/local id history
thermo 100
dump dl all local 10 contacts.dump {cols}
dump_modify dl format "{' '.join(['%.16g'] * len(COLUMNS))}"
run {BOND_STEPS}
neigh_modify every 100000 delay 100000 check no
fix mv g2 move wiggle 0 0 {AMPLITUDE} {PERIOD}
run {WIGGLE_STEPS}
"""


def test_separated_bond_comes_back_as_a_new_contact(tmp_path):
    run = run_liggghts(script(), tmp_path)
    log = run.log_path.read_text()
    assert log.count("Neighbor list builds = 0") == 2, "a neighbour rebuild would drop the history anyway"
    frames = {step: df for step, _, df in read_dump_local(tmp_path / "contacts.dump", columns=COLUMNS)}
    before = frames[BOND_STEPS]
    assert before.state.tolist() == [STATE_CODES["BOND"]], "the pair did not bond before the pull"
    # by the prescribed motion: centre distance d(t) = 2R - U0 + A sin(2 pi t / T) from the pull's start
    gap = lambda step: 2 * R - U0 + AMPLITUDE * math.sin(2 * math.pi * (step - BOND_STEPS) * DT / PERIOD)
    assert max(gap(s) for s in range(BOND_STEPS, BOND_STEPS + WIGGLE_STEPS)) > BOND_RANGE_FACTOR * 2 * R
    back = [s for s in frames if s > BOND_STEPS + PERIOD / 2 / DT and len(frames[s]) and gap(s) < 2 * R]
    assert len(back) > 20, "the pair did not come back into contact"
    for s in back:
        row = frames[s].iloc[0]
        assert row.state == STATE_CODES["COMPACTION"], f"step {s}: the old bond revived (state {row.state})"
        assert row.u_ref == 0.0 and row.uv == 0.0
        u = 2 * R - gap(s)
        # Eq. (12) of the present overlap (the neck of a compaction contact), not the bond's neck
        assert math.isclose(row.neck, math.sqrt(R * u / 2), rel_tol=1e-6), (s, row.neck, math.sqrt(R * u / 2))
    assert np.isclose(before.neck.iloc[0], math.sqrt(R * U0 / 2), rtol=1e-9)   # it bonded at a0 (A13)
