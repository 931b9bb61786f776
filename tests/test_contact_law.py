"""The sintering contact law (normal_model_sinter.h) on two-particle systems, each checked
against an independent calculation: reference_two_particle.py (scipy) or a hand formula."""
import math

import numpy as np
import pytest

import reference_two_particle as ref
from harness import patch
from two_particle import CONTACT_DUMP_COLUMNS, CONTACT_DUMP_FORMAT, TwoParticle

T_SINTER = 1673.15
D0_SCALE = 1e4          # speeds diffusion up so a whole neck grows in ~1e5 steps (time scaling)
NIAL_D0 = {"D0_11": ref.NIAL_NIAL.D0 * D0_SCALE}
MIXED_D0 = {"D0_12": ref.NIAL_AL2O3.D0 * D0_SCALE}


def compare_with_reference(tp: TwoParticle, pair: ref.Pair, folder, variables, D0_scale=D0_SCALE, T=T_SINTER):
    h = tp.run(folder, variables=variables)
    m1, m2 = h.mass1.iloc[0], h.mass2.iloc[0]
    sol, t_switch, a_max = ref.integrate(pair, T, tp.r1, tp.r2, m1, m2, tp.u0, tp.steps * tp.dt,
                                         load=tp.load, D0_scale=D0_scale)
    sint = h[(h.state == 1) & (h.time > 0)]
    assert len(sint) > 20, "too few sintering frames to compare"
    y = sol.sol(sint.time.to_numpy())
    rel_a = np.abs(sint.neck.to_numpy() / y[3] - 1)
    rel_u = np.abs(sint.u.to_numpy() / y[0] - 1)
    return h, t_switch, a_max, rel_a, rel_u


# (r1, r2, load, dt, steps, dump interval): loaded pairs sinter ~30x faster, so finer steps
# the fast suite (-m "not slow") keeps the free equal pair
@pytest.mark.parametrize("r1,r2,load,dt,steps,every", [
    pytest.param(2e-6, 2e-6, 0.0, 2.5e-6, 480000, 400, id="equal-free"),
    pytest.param(2e-6, 2e-6, 1e-4, 1e-6, 150000, 50, id="equal-load", marks=pytest.mark.slow),
    pytest.param(3e-6, 1.5e-6, 1e-4, 1e-6, 150000, 50, id="unequal-load", marks=pytest.mark.slow),
    pytest.param(3e-6, 1.5e-6, 0.0, 2.5e-6, 480000, 400, id="unequal-free", marks=pytest.mark.slow)])
def test_like_pair_follows_eq_4_to_14(tmp_path, r1, r2, load, dt, steps, every):
    tp = TwoParticle(r1=r1, r2=r2, load=load, dt=dt, steps=steps, every=every)
    h, t_switch, a_max, rel_a, rel_u = compare_with_reference(tp, ref.NIAL_NIAL, tmp_path, NIAL_D0)
    assert rel_a.max() <= 0.01, f"neck radius off by {rel_a.max():.3%}"
    assert rel_u.max() <= 0.01, f"overlap off by {rel_u.max():.3%}"
    assert t_switch is not None and t_switch < tp.steps * tp.dt, "reference never reached a_max"
    first_bond = h[h.state == 2].time.min()
    assert abs(first_bond / t_switch - 1) <= 0.01, (first_bond, t_switch)
    # the bond keeps the neck it had at a_max
    assert h[h.state == 2].neck.iloc[-1] == pytest.approx(a_max, rel=0.01)


@pytest.mark.slow
def test_arrhenius_rate_ratio(tmp_path):
    """At the same neck radius (hence the same driving force and viscosity factor a^4), the
    viscous approach rate du_v/dt scales as D_eff(T1)/D_eff(T2), Eq. (8)-(10)."""
    rates = {}
    for T in (1673.15, 1573.15):
        tp = TwoParticle(program=f"start {T} hold 1e9", steps=20000, every=10)
        h = tp.run(tmp_path / str(T), variables={"D0_11": ref.NIAL_NIAL.D0 * 1e3})
        s = h[(h.time > 0) & (h.state == 1)]
        a, uv, t = s.neck.to_numpy(), s.uv.to_numpy(), s.time.to_numpy()
        rate = np.gradient(uv, t)
        target = 0.4 * min(tp.r1, tp.r2)
        assert a[-1] > target
        rates[T] = np.interp(target, a, rate)
    D_hot, D_cold = ref.NIAL_NIAL.D_eff(1673.15), ref.NIAL_NIAL.D_eff(1573.15)
    assert rates[1673.15] / rates[1573.15] == pytest.approx(D_hot / D_cold, rel=0.01)
    assert D_hot / D_cold > 2.0      # the test means something: the two rates differ


def test_mixed_pair_no_driving_force(tmp_path):
    free = TwoParticle(type1=1, type2=2, steps=20000, every=500).run(tmp_path / "free", variables=MIXED_D0)
    assert (free[free.time > 0].state == 1).all()
    assert free.u.iloc[-1] <= free.u.iloc[0] * 1.0001, "mixed pair approached without load"
    necks = free[free.time > 0].neck
    assert necks.iloc[-1] <= necks.iloc[0] * 1.0001


def test_mixed_pair_viscous_approach_under_load(tmp_path):
    """No driving force (A2), but a load: the viscous approach and neck growth follow the reference
    and the pair bonds when a reaches a_max = r_min sin(psi/2) (Eq. 14), at the reference's time."""
    tp = TwoParticle(type1=1, type2=2, load=1e-4, dt=5e-6, steps=120000, every=400)
    h, t_switch, a_max, rel_a, rel_u = compare_with_reference(tp, ref.NIAL_AL2O3, tmp_path, MIXED_D0)
    assert rel_a.max() <= 0.01 and rel_u.max() <= 0.01, (rel_a.max(), rel_u.max())
    assert h.u.iloc[-1] > 5 * tp.u0, "no viscous approach under load"
    assert t_switch is not None and t_switch < 0.5 * tp.steps * tp.dt, "reference never reached a_max"
    bonded = h[h.state == 2]
    assert len(bonded) > 0, "the loaded mixed pair never bonded"
    # the first bond frame is within one dump interval after the reference's switch
    assert t_switch <= bonded.time.min() <= t_switch * 1.01 + tp.every * tp.dt, (bonded.time.min(), t_switch)
    assert bonded.neck.iloc[-1] == pytest.approx(a_max, rel=0.01)
    assert (bonded.neck.diff().dropna() == 0).all(), "a bond's neck changed"


def test_compaction_elastic_force_eq1(tmp_path):
    """Below the activation temperature: a static load P gives the Hertz overlap (P/K)^(2/3)."""
    P = 1e-3
    tp = TwoParticle(program="start 293.15 hold 1e9", load=P, steps=40000, every=1000, u0_ratio=1e-4)
    h = tp.run(tmp_path)
    E = ref.NIAL_NIAL.E_eff
    K = 4 / 3 * E * math.sqrt(tp.r1 * tp.r2 / (tp.r1 + tp.r2))
    assert (h.state.dropna() == 0).all()
    assert h.u.iloc[-1] == pytest.approx((P / K) ** (2 / 3), rel=1e-3)


def test_compaction_restitution(tmp_path):
    """Normal impact: rebound/impact speed equals the integrated Kelvin-Voigt Hertz law, Eq. (1)."""
    v0 = 0.05
    r = 2e-6
    tp = TwoParticle(program="start 293.15 hold 1e9", steps=4000, every=4000, u0_ratio=-0.01, dt=2e-7)
    script = patch(tp.script(), "velocity all set 0.0 0 0 units box",
                                 f"velocity g1 set 0 0 {v0 / 2} units box\nvelocity g2 set 0 0 {-v0 / 2} units box")
    script = patch(script, "thermo_style custom step time f_temp", "variable vrel equal vz[2]-vz[1]\nthermo_style custom step time f_temp v_vrel")
    from harness import run_liggghts
    run = run_liggghts(script, tmp_path)
    v_end = run.thermo[-1]["vrel"].iloc[-1]
    m = tp.density * 4 / 3 * math.pi * r ** 3
    e_ref = ref.hertz_impact(ref.NIAL_NIAL.E_eff, r / 2, m / 2, ref.NIAL_NIAL.restitution, v0)
    assert v_end / v0 == pytest.approx(e_ref, rel=0.005)
    assert 0.3 < e_ref < 0.7


def test_cooling_bond_carries_tension_and_is_symmetric(tmp_path):
    """Sinter briefly, cool (all sintering contacts become bonds), then pull: the bond holds,
    stretches by P / (2 E a) from its rest overlap, and forces obey Newton's third law."""
    program = "start 1673.15 hold 0.05 ramp 1573.15 rate 2000"
    P = 2e-5
    results = {}
    for order in ((1, 2), (2, 1)):
        tp = TwoParticle(type1=order[0], type2=order[1], program=program, tension=P, tension_from=30000,
                         steps=60000, every=500, load=1e-4)
        h = tp.run(tmp_path / f"{order[0]}{order[1]}", variables=MIXED_D0)
        results[order] = h
        last = h.iloc[-1]
        assert last.state == 2, "contact did not become a bond on cooling"
        E = ref.NIAL_AL2O3.E_eff
        u_rest = last.u_ref * last.r1 * last.r2 / (last.r1 + last.r2)   # u_ref is over the effective radius (A12)
        assert last.u == pytest.approx(u_rest - P / (2 * E * last.neck), rel=1e-3), "bond stretch != P/(2 E a)"
        assert last.u < u_rest, "the pull did not stretch the bond"
        # Newton's third law on the particles (only contact + external forces act)
        assert last.fz1 == pytest.approx(-last.fz2, rel=1e-9, abs=1e-12)
    a, b = results[(1, 2)], results[(2, 1)]
    np.testing.assert_allclose(a.neck.to_numpy(), b.neck.to_numpy(), rtol=1e-12)
    np.testing.assert_allclose(a.u.to_numpy(), b.u.to_numpy(), rtol=1e-9)


@pytest.mark.mpi
def test_history_survives_rank_crossing(tmp_path):
    """A sintering pair drifts across the processor boundary x = 0 (2 ranks): the per-contact
    history migrates with the atoms, so a(t) equals the 1-rank run."""
    tp = TwoParticle(drift=2e-5, steps=40000, every=400, boundary="f f f")
    one = tp.run(tmp_path / "np1", variables=NIAL_D0)
    two = tp.run(tmp_path / "np2", nprocs=2, variables=NIAL_D0)
    log = (tmp_path / "np2" / "log.liggghts").read_text()
    assert "2 by 1 by 1 MPI processor grid" in log
    assert one.x1.iloc[0] < 0 < one.x1.iloc[-1], "the pair did not cross x = 0"
    assert (one.state.iloc[1:] == 1).all()
    np.testing.assert_allclose(two.neck.to_numpy()[1:], one.neck.to_numpy()[1:], rtol=1e-9)
    np.testing.assert_allclose(two.u.to_numpy(), one.u.to_numpy(), rtol=1e-9)


def test_history_survives_restart(tmp_path):
    """Stop mid-sintering, write a restart file, resume from it: the neck, viscous overlap and
    state continue exactly as in the uninterrupted run."""
    from harness import materials, run_liggghts
    tp = TwoParticle(steps=20000, every=1000)
    full = tp.run(tmp_path / "full", variables=NIAL_D0)
    first = patch(tp.script(), "run 20000", "run 10000\nwrite_restart state.restart")
    run_liggghts(first, tmp_path / "split", variables=NIAL_D0)
    second = ("read_restart state.restart\nnewton off\ncommunicate single vel yes\nneighbor 5e-7 bin\nneigh_modify delay 0\n"
              + materials()) + f"""
pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature {tp.program}
fix integr all nve/sphere
timestep {tp.dt}
compute cpgl all pair/gran/local id history
dump dp all custom {tp.every} particles.dump id type x y z radius mass fx fy fz
dump_modify dp sort id format "%d %d %.16g %.16g %.16g %.16g %.16g %.16g %.16g %.16g"
dump dl all local {tp.every} contacts.dump {CONTACT_DUMP_COLUMNS}
dump_modify dl format "{CONTACT_DUMP_FORMAT}"
run 10000
"""
    (tmp_path / "split" / "particles.dump").unlink()
    run_liggghts(second, tmp_path / "split", variables=NIAL_D0)
    from two_particle import history
    resumed = history(tmp_path / "split", tp.dt).set_index("step")
    ref_rows = full.set_index("step").loc[resumed.index]
    assert resumed.index.min() == 10000 and resumed.index.max() == 20000
    assert (resumed.state == 1).all()
    np.testing.assert_allclose(resumed.neck, ref_rows.neck, rtol=1e-12)
    np.testing.assert_allclose(resumed.uv, ref_rows.uv, rtol=1e-12)
    np.testing.assert_allclose(resumed.u, ref_rows.u, rtol=1e-12)


def test_a_restart_of_another_contact_model_is_refused(tmp_path):
    """A restart file's contact histories read by a pair style with another number of history
    values (here Hertz's 3 shear values against the sinter model's 10): LIGGGHTS' fix
    contact/history stops with one ERROR, not the values read into the wrong slots."""
    from harness import materials, run_liggghts
    tp = TwoParticle(steps=2000, every=1000)
    run_liggghts(patch(tp.script(), "run 2000", "run 1000\nwrite_restart state.restart"), tmp_path, variables=NIAL_D0)
    second = ("read_restart state.restart\nnewton off\ncommunicate single vel yes\nneighbor 5e-7 bin\n"
              "neigh_modify delay 0\n" + materials()) + f"""
pair_style gran model hertz tangential history
pair_coeff * *
fix integr all nve/sphere
timestep {tp.dt}
run 10
"""
    run = run_liggghts(second, tmp_path, variables=NIAL_D0, expect_fail=True)
    lines = [line for line in run.stdout.splitlines() if line.startswith("ERROR")]
    assert len(lines) == 1, run.tail()
    assert "saved simulation state used different contact history model - can not restart" in lines[0], lines[0]
