"""Rules of the contact's life that a wrong model would break, each against a hand calculation
from the dumped positions and forces (never the code's own history slots): the activation
temperatures (Sec. 3.3: NiAl 683 degC, Al2O3 899 degC), a contact formed hot starts at the neck
floor and grows by Eq. (13) (A1, A14), the normal force is continuous at the switch to the bond and
the bond's stiffness is 2 E a (A12), the bond acts up to 1.02 (r1 + r2) and no further (A12), a
contact formed while cooling stays a compaction contact (A13), Coulomb friction mu F_n (A5)."""
from __future__ import annotations

import math

import numpy as np
import pytest

import reference_two_particle as ref
from harness import material_table, patch, run_liggghts
from liggghts_sinter.contact_layout import local_columns
from two_particle import TwoParticle

TABLE = material_table()
NIAL_D0 = {"D0_11": ref.NIAL_NIAL.D0 * 1e4}       # time scaling of the diffusion (A9)
RAMP = 2000.0                                        # heating rate of the activation test [K/s]


def _dump_rows(path):
    """{step: rows (list of float lists)} of a LIGGGHTS dump (custom or local), parsed directly:
    thousands of two-particle frames, where the package's frame-by-frame reader is slow."""
    out, step, lines = {}, None, path.read_text().splitlines()
    k = 0
    while k < len(lines):
        if lines[k].startswith("ITEM: TIMESTEP"):
            step = int(lines[k + 1])
            n = int(lines[k + 3])
            k += 9                       # TIMESTEP, step, NUMBER, n, BOX BOUNDS + 3 lines, the column line
            out[step] = [[float(v) for v in line.split()] for line in lines[k:k + n]]
            k += n
        else:
            k += 1
    return out


def particles(folder):
    """{step: (positions [2, 3], forces [2, 3], masses [2])} of a two-particle run (ids 1, 2), from
    the dump of two_particle.py (id type x y z radius mass fx fy fz)."""
    out = {}
    for step, rows in _dump_rows(folder / "particles.dump").items():
        a = np.array(sorted(rows))
        out[step] = (a[:, 2:5], a[:, 7:10], a[:, 6])
    return out


def contact_history(folder):
    """{step: (state, neck)} of the pair's contact row (state 0 and neck 0 when there is none)."""
    columns = local_columns()              # the dump of two_particle.py: id columns + history slots
    state, neck = columns.index("state"), columns.index("neck")
    return {step: (rows[0][state], rows[0][neck]) if rows else (0.0, 0.0)
            for step, rows in _dump_rows(folder / "contacts.dump").items()}


@pytest.mark.parametrize("types,T_act_C", [((1, 1), 683.0), ((2, 2), 899.0), ((1, 2), 683.0)],
                         ids=["NiAl", "Al2O3", "mixed"])
def test_sintering_starts_at_the_papers_activation_temperature(tmp_path, types, T_act_C):
    """Heating at 2000 K/s through 650 -> 950 degC: a touching pair turns from compaction to
    sintering at the paper's activation temperature (Sec. 3.3; the mixed pair with NiAl, A6),
    within one dump interval; Al2O3 pairs stay elastic 216 K longer than NiAl."""
    T0 = 650 + 273.15
    tp = TwoParticle(type1=types[0], type2=types[1], program=f"start {T0} ramp {950 + 273.15} rate {RAMP}",
                     steps=15000, every=20, load=1e-5)
    run_liggghts(tp.script(), tmp_path, variables={"D0_11": 1e-30, "D0_22": 1e-30, "D0_12": 1e-30})   # T only
    hist = contact_history(tmp_path)
    steps = np.array(sorted(hist))
    state = np.array([hist[s][0] for s in steps])
    T = T0 + RAMP * steps * tp.dt
    first = int(np.argmax(state == 1))
    assert state[first] == 1 and (state[:first] == 0).all() and (state[first:] == 1).all()
    T_act = T_act_C + 273.15
    assert T[first] >= T_act - 1e-6 and T[first - 1] < T_act, (T[first - 1], T[first], T_act)


def test_contact_formed_hot_starts_at_the_neck_floor_and_grows_by_eq_13(tmp_path):
    """Two NiAl particles meet at 1400 degC: the contact sinters from its first step (T > T_act)
    with a = max(sqrt(r_min u / 2), floor r_min) (Eq. 12, A1), then a^2 grows by 2 r_min du each
    step (Eq. 13, A14), recomputed here from the dumped positions alone."""
    tp = TwoParticle(u0_ratio=-1e-3, steps=1500, every=1, load=1e-5)
    run_liggghts(tp.script(), tmp_path, variables=NIAL_D0)
    frames, hist = particles(tmp_path), contact_history(tmp_path)
    steps = sorted(frames)
    u = np.array([tp.r1 + tp.r2 - np.linalg.norm(frames[s][0][1] - frames[s][0][0]) for s in steps])
    state = np.array([hist[s][0] for s in steps])
    neck = np.array([hist[s][1] for s in steps])
    touching = u > 0
    assert u[0] < 0 and touching.sum() > 100 and touching[np.argmax(touching):].all()
    assert (state[touching] == 1).all(), "a contact formed hot did not sinter from its first step"
    rmin = min(tp.r1, tp.r2)
    floor = TABLE.neck_floor * rmin
    u = u[touching]
    a2 = max(rmin * u[0] / 2, floor ** 2)          # Eq. (12) at the first touch, floored (A1)
    expected = [math.sqrt(a2)]
    for k in range(1, len(u)):
        a2 = max(a2 + 2 * rmin * (u[k] - u[k - 1]), floor ** 2)
        expected.append(math.sqrt(a2))
    assert neck[touching][0] == pytest.approx(floor, rel=1e-9), "the first neck is not the floor"
    np.testing.assert_allclose(neck[touching], expected, rtol=1e-6)
    assert neck[-1] > 3 * floor, "the neck did not grow: the comparison means nothing"


def test_bond_continuous_at_the_switch_stiffness_2Ea_and_range_1_02(tmp_path):
    """Sinter under a load for 0.05 s, cool (A13: the sintering contact bonds), then pull particle 2
    away at constant speed (particle 1 held) and push it back:
    - the elastic force does not jump at the switch (the bond's spring takes the sintering force,
      A12), although the driving force of Eq. (11), which ends there, is a sizeable part of it; the
      bond's dashpot (A4) adds c_n v from the switch on (the pair still approaches by viscous flow);
    - while bonded, dF/du = 2 E a (E of Eq. 2, a the neck at the switch);
    - the bond pulls up to a separation of 1.02 (r1 + r2) and not beyond; once beyond, the history
      is gone, and the pair touching again while cooling is a compaction contact (A12, A13)."""
    P, v, steps_pull = 1e-4, 8e-5, 1500
    tp = TwoParticle(program="start 1673.15 hold 0.05 ramp 1573.15 rate 2000", load=P, steps=5200, every=1)
    after = (f"run {tp.steps}\nunfix load1\nunfix load2\nunfix integr\nneigh_modify every 1 delay 0 check no\n"
             f"fix hold g1 move linear 0 0 0\nfix pull g2 move linear 0 0 {v}\nrun {steps_pull}\n"
             f"unfix pull\nfix push g2 move linear 0 0 {-v}\nrun {steps_pull}\n")
    run_liggghts(patch(tp.script(), f"run {tp.steps}\n", after), tmp_path, variables=NIAL_D0)
    frames, hist = particles(tmp_path), contact_history(tmp_path)
    steps = sorted(frames)
    radsum = tp.r1 + tp.r2
    d = np.array([np.linalg.norm(frames[s][0][1] - frames[s][0][0]) for s in steps])
    fz2 = np.array([frames[s][1][1][2] for s in steps])
    loaded = np.array([s <= tp.steps for s in steps])
    Fc = fz2 + np.where(loaded, P, 0.0)              # contact force on particle 2 (+z: repulsive)
    state = np.array([hist[s][0] for s in steps])

    # the switch: last sintering step, first bond step (the cooling ramp starts at step 5000)
    k = int(np.argmax(state == 2))
    assert state[k - 1] == 1 and 4990 < steps[k] < 5010, (steps[k], state[k - 1])
    a = hist[steps[k]][1]
    half = math.radians(ref.NIAL_NIAL.psi_deg) / 2
    assert a < math.sin(half) * min(tp.r1, tp.r2), "bonded at a_max, not by cooling"
    reff = tp.r1 * tp.r2 / radsum
    F_drive = math.pi * ref.NIAL_NIAL.gamma * (4 * reff * (1 - math.cos(half)) + a * math.sin(half))   # Eq. (11)
    assert F_drive > 0.1 * P
    # the force at step k uses the half-step velocity (x_k - x_{k-1}) / dt (velocity Verlet); from
    # step k on, the bond's dashpot c_n v acts (Eq. 1 damping, A4): c_n = 2 sqrt(5/6) |beta| sqrt(k m_eff)
    e = TABLE.contact_value("restitution", 1, 1)
    beta = math.log(e) / math.sqrt(math.log(e) ** 2 + math.pi ** 2)
    m1, m2 = frames[steps[0]][2]
    m = m1 * m2 / (m1 + m2)
    c_n = 2 * math.sqrt(5 / 6) * abs(beta) * math.sqrt(2 * ref.NIAL_NIAL.E_eff * a * m)
    approach = -(d[k] - d[k - 1]) / tp.dt
    elastic_k = Fc[k] - c_n * approach              # the bond's spring force at the switch
    # tolerance: the Hertz spring's change over the switching step (measured: 4 % of F_drive); a
    # rest overlap without the driving force would jump by F_drive
    assert abs(elastic_k - Fc[k - 1]) < 0.1 * F_drive, (elastic_k, Fc[k - 1], F_drive)
    print(f"switch: contact force {Fc[k - 1]:.4e} N before, spring {elastic_k:.4e} N after, "
          f"dashpot {c_n * approach:.3e} N, driving force {F_drive:.3e} N")

    # bonded and moving apart at constant speed: dF/du = 2 E a (u = radsum - d)
    pulling = np.array([tp.steps < s <= tp.steps + steps_pull for s in steps]) & (d < 1.02 * radsum * (1 - 1e-4))
    assert pulling.sum() > 50 and (state[pulling] == 2).all()
    slope = np.polyfit(radsum - d[pulling], Fc[pulling], 1)[0]
    assert slope == pytest.approx(2 * ref.NIAL_NIAL.E_eff * a, rel=1e-3)
    assert Fc[pulling][-1] < -10 * P, "the bond was not pulled into tension"

    # the range: tension right up to 1.02 (r1 + r2), nothing beyond; the history is dropped
    beyond = d > 1.02 * radsum * (1 + 1e-4)
    assert beyond.sum() > 50 and np.all(Fc[beyond] == 0.0)
    assert (state[beyond] == 0).all(), "a bond survived beyond 1.02 (r1 + r2)"
    # pushed back into contact at T > T_act while cooling: compaction, no new sintering (A13)
    again = np.array([s > tp.steps + steps_pull for s in steps]) & (d < radsum)
    assert again.sum() > 50 and (state[again] == 0).all() and (Fc[again] > 0).all()


def test_sliding_contact_carries_mu_times_the_normal_force(tmp_path):
    """Cold NiAl pair pressed together, then pushed sideways (x) with 10 mu times the normal load:
    the pair slides, and the contact force's tangential part is mu F_n (Coulomb, A5; mu of the
    table), from the dumped forces minus the applied ones."""
    P = 1e-4
    mu = TABLE.contact_value("friction", 1, 1)
    Ft = 10 * mu * P
    tp = TwoParticle(program="start 293.15 hold 1e9", load=P, steps=20000, every=100, u0_ratio=1e-4, dt=1e-6)
    side = f"fix side1 g1 addforce {-Ft} 0 0\nfix side2 g2 addforce {Ft} 0 0\n"
    script = patch(tp.script(), f"run {tp.steps}\n", f"run {tp.steps}\n{side}run 400\n")
    script = patch(script, f"dump dp all custom {tp.every} ", "dump dp all custom 10 ")
    run_liggghts(script, tmp_path)
    frames = particles(tmp_path)
    late = [s for s in sorted(frames) if s > tp.steps + 200]      # sliding (the first steps stick)
    assert len(late) >= 15
    ratios = []
    for s in late:
        x, f, _ = frames[s]
        n = (x[1] - x[0]) / np.linalg.norm(x[1] - x[0])
        Fc = f[1] - np.array([Ft, 0.0, -P])           # contact force on particle 2
        Fn = Fc @ n
        ratios.append(np.linalg.norm(Fc - Fn * n) / Fn)
    np.testing.assert_allclose(ratios, mu, rtol=1e-6)
