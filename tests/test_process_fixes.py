"""compute sinter/density (Eq. 15-16) and fix sinter/press, against hand calculations."""
import math

import numpy as np
import pytest

from harness import materials, run_liggghts

RHO_NIAL, RHO_AL2O3 = 5910.0, 3970.0
ALPHA_NIAL, ALPHA_AL2O3 = 11.5e-6, 7.4e-6
A = 4e-6          # lattice spacing [m]
R = 1.9e-6        # particle radius at 20 degC [m]: spheres do not touch


def lattice_script(T_kelvin: float) -> str:
    """5x5x5 simple cubic lattice, atoms 1-100 NiAl, 101-125 Al2O3: exactly 80/20 by volume."""
    return f"""atom_style granular
atom_modify map array
boundary p p p
newton off
communicate single vel yes
units si
lattice sc {A} origin 0.5 0.5 0.5
region box block 0 {5 * A} 0 {5 * A} 0 {5 * A} units box volume_limit 1e-20
create_box 3 box
create_atoms 1 box
group al2o3 id > 100
set group al2o3 type 2
set type 1 diameter {2 * R} density {RHO_NIAL}
set type 2 diameter {2 * R} density {RHO_AL2O3}
neighbor 2e-7 bin
neigh_modify delay 0
{materials()}pair_style gran model sinter tangential history
pair_coeff * *
fix temp all sinter/temperature start {T_kelvin} hold 1 expansion {ALPHA_NIAL} {ALPHA_AL2O3} 0 reference 293.15
compute rho all sinter/density temp density {RHO_NIAL} {RHO_AL2O3} 0
thermo_style custom step atoms c_rho[1] c_rho[2] c_rho[3] c_rho[4] c_rho[5]
thermo_modify format float %.15g
timestep 1e-10
run 0
variable r equal c_rho
print "RHO_REL ${{r}}"
"""


@pytest.mark.parametrize("T_celsius", [20.0, 1400.0])
def test_density_eq15_eq16_on_lattice(tmp_path, T_celsius):
    run = run_liggghts(lattice_script(T_celsius + 273.15), tmp_path)
    row = run.thermo[-1].iloc[-1]
    dT = T_celsius - 20.0
    g1, g2 = 1 + ALPHA_NIAL * dT, 1 + ALPHA_AL2O3 * dT
    rho_theo = 0.8 * RHO_NIAL / g1 ** 3 + 0.2 * RHO_AL2O3 / g2 ** 3          # Eq. (16) by hand
    v0 = 4 / 3 * math.pi * R ** 3
    V_box = (5 * A) ** 3
    mass = (100 * RHO_NIAL + 25 * RHO_AL2O3) * v0
    assert row["Atoms"] == 125
    printed = [l for l in run.stdout.splitlines() if l.startswith("RHO_REL")]
    assert float(printed[0].split()[1]) == pytest.approx(row["rho[1]"], rel=1e-5)   # scalar usable between runs
    assert row["rho[2]"] == pytest.approx(rho_theo, rel=1e-12)
    assert row["rho[3]"] == pytest.approx(mass / V_box, rel=1e-12)
    assert row["rho[1]"] == pytest.approx(mass / V_box / rho_theo, rel=1e-12)   # Eq. (15)
    assert row["rho[4]"] == pytest.approx(V_box, rel=1e-12)
    assert row["rho[5]"] == pytest.approx(v0 * (100 * g1 ** 3 + 25 * g2 ** 3), rel=1e-12)
    if T_celsius == 20.0:
        assert row["rho[2]"] == pytest.approx(5522.0, rel=1e-12)             # 0.8*5910 + 0.2*3970
        assert row["rho[1]"] == pytest.approx(math.pi / 6 * (2 * R / A) ** 3, rel=1e-12)
