"""Eq. (13) in a deforming box: two NiAl particles, no time integration, brought together only by
an affine box deformation (fix deform remap x, as fix sinter/press moves particles). The neck must
follow a^2 = a0^2 + 2 r_min (u - u0), Eq. (12)-(13) integrated by hand; a neck grown from the particle
velocities (all zero here) would stay at a0."""
import math

import pytest

from harness import material_table, materials, preamble, run_liggghts

R = 2e-6
Z0 = 1.99e-6            # centres at -Z0, +Z0: overlap u0 = 2 (R - Z0)


def test_neck_grows_with_affine_approach(tmp_path):
    script = f"""{preamble()}region box block -6e-6 6e-6 -6e-6 6e-6 -6e-6 6e-6 units box volume_limit 1e-20
create_box 3 box
neighbor 5e-7 bin
neigh_modify delay 0
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
create_atoms 1 single 0 0 -{Z0} units box
create_atoms 1 single 0 0 {Z0} units box
set atom * diameter {2 * R} density {material_table().type("NiAl").values["density"]}
fix temp all sinter/temperature start 1673.15 hold 1
compute census all sinter/contacts
variable d equal z[2]-z[1]
variable neck equal c_census[1][4]
thermo_style custom step v_d v_neck
thermo_modify format float %.15g
thermo 100
timestep 1e-9
run 1
fix squeeze all deform 1 z scale 0.998 remap x
run 1000
"""
    run = run_liggghts(script, tmp_path)
    first, last = run.thermo[0].iloc[-1], run.thermo[-1].iloc[-1]
    u0, u1 = 2 * R - first.d, 2 * R - last.d
    a0 = math.sqrt(R * u0 / 2)                              # Eq. (12), r_min = R
    assert first.neck == pytest.approx(a0 / R, rel=1e-9)
    assert u1 > u0 * 1.3                                    # the deformation did squeeze
    # fix deform remaps after the forces: the last neck update saw 999 of the 1000 remaps (d is linear in t)
    u_seen = u0 + (u1 - u0) * 999 / 1000
    a1 = math.sqrt(a0 ** 2 + 2 * R * (u_seen - u0))         # Eq. (13) by hand
    assert last.neck == pytest.approx(a1 / R, rel=1e-6)
