"""Independent reference for two-particle tests: the paper's Eq. (1)-(14) for one contact,
written from the paper (not from the C++), integrated with scipy's stiff solver.

State y = [u, w, u_v, a]: overlap u (> 0 when the spheres interpenetrate), its rate w = du/dt
(= -v_rn), viscous overlap u_v of the Maxwell element and neck radius a. The two particles
are free bodies pushed together by an external force P on each (P = 0: no load):
    m_eff du/dt^2 = P - F_n,   F_n = F_e - F_sint                  (Eq. 6: no parallel damping, A4)
    F_e = 4/3 E sqrt(r) (u - u_v)^(3/2)                              (Eq. 1, Maxwell spring)
    du_v/dt = F_e / eta,  eta = pi a^4 / (8 D_eff)                   (Eq. 5, 7, 8)
    D_eff = D0 exp(-dH/(R T)) delta Omega / (k_B T)                  (Eq. 9, 10)
    F_sint = pi gamma [4 r (1 - cos(psi/2)) + a sin(psi/2)]          (Eq. 11)
    a(0) = sqrt(r_min u0 / 2),  da/dt = r_min w / a                  (Eq. 12, 13)
    ends when a = r_min sin(psi/2)                                   (Eq. 14)
Compaction (hertz_impact): m_eff du/dt^2 = -(K u^(3/2) + c_n w), Eq. (1), with
c_n = 2 sqrt(5/6) |beta| sqrt(2 E sqrt(r u) m_eff), beta = ln e / sqrt(ln^2 e + pi^2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from harness import material_table

KB = 1.380649e-23
R_GAS = 8.314462618


@dataclass
class Pair:
    E1: float
    nu1: float
    E2: float
    nu2: float
    omega: float
    D0: float
    dH: float
    delta: float
    gamma: float
    psi_deg: float
    drive: bool
    restitution: float = 0.5

    @property
    def E_eff(self) -> float:  # Eq. (2)
        return 1.0 / ((1 - self.nu1 ** 2) / self.E1 + (1 - self.nu2 ** 2) / self.E2)

    def D_eff(self, T: float) -> float:  # Eq. (9)-(10)
        return self.D0 * math.exp(-self.dH / (R_GAS * T)) * self.delta * self.omega / (KB * T)


def table_pair(table, a, b) -> Pair:
    """The constants of the pair of types a, b (ids or names) from a material table
    (liggghts_sinter.materials); the equations above stay independent of the C++."""
    ta, tb = table.type(a), table.type(b)
    v = {k: table.pair(k, a, b) for k in ("Omega", "D0", "dH", "delta", "gamma", "psi", "drive")}
    return Pair(ta.values["E"], ta.values["nu"], tb.values["E"], tb.values["nu"], v["Omega"], v["D0"], v["dH"],
                v["delta"], v["gamma"], v["psi"], bool(v["drive"]), table.contact_value("restitution", a, b))


_TABLE = material_table()       # examples/materials/nial_al2o3.toml
NIAL_NIAL = table_pair(_TABLE, "NiAl", "NiAl")
AL2O3_AL2O3 = table_pair(_TABLE, "Al2O3", "Al2O3")
NIAL_AL2O3 = table_pair(_TABLE, "NiAl", "Al2O3")


def sphere_mass(radius: float, density: float) -> float:
    return density * 4.0 / 3.0 * math.pi * radius ** 3


def integrate(pair: Pair, T: float, r1: float, r2: float, m1: float, m2: float, u0: float,
              t_end: float, load: float = 0.0, D0_scale: float = 1.0):
    """Returns (solution with dense output, time at which a reaches a_max or None)."""
    reff = r1 * r2 / (r1 + r2)
    rmin = min(r1, r2)
    meff = m1 * m2 / (m1 + m2)
    E = pair.E_eff
    K = 4.0 / 3.0 * E * math.sqrt(reff)
    mobility = 8.0 * pair.D_eff(T) * D0_scale / math.pi       # 1/eta = mobility / a^4
    half = math.radians(pair.psi_deg) / 2.0
    a_max = rmin * math.sin(half)

    def rhs(t, y):
        u, w, uv, a = y
        ue = u - uv
        Fe = K * math.copysign(abs(ue) ** 1.5, ue)
        Fs = math.pi * pair.gamma * (4 * reff * (1 - math.cos(half)) + a * math.sin(half)) if pair.drive else 0.0
        Fn = Fe - Fs
        return [w, (load - Fn) / meff, Fe * mobility / a ** 4, rmin * w / a]

    def reach_max(t, y):
        return y[3] - a_max
    reach_max.terminal = True
    reach_max.direction = 1

    y0 = [u0, 0.0, 0.0, math.sqrt(rmin * u0 / 2.0)]
    sol = solve_ivp(rhs, (0.0, t_end), y0, method="Radau", rtol=1e-9, atol=[1e-16, 1e-12, 1e-16, 1e-16],
                    dense_output=True, events=reach_max)
    assert sol.status >= 0, sol.message
    t_switch = float(sol.t_events[0][0]) if len(sol.t_events[0]) else None
    return sol, t_switch, a_max


def hertz_impact(E: float, reff: float, meff: float, restitution: float, v0: float) -> float:
    """Rebound speed / impact speed of a Kelvin-Voigt Hertz contact (Eq. 1) with the damping above."""
    K = 4.0 / 3.0 * E * math.sqrt(reff)
    ln_e = math.log(restitution)
    beta = ln_e / math.sqrt(ln_e ** 2 + math.pi ** 2)

    def rhs(t, y):
        u, w = y
        up = max(u, 0.0)
        cn = 2.0 * math.sqrt(5.0 / 6.0) * abs(beta) * math.sqrt(2.0 * E * math.sqrt(reff * up) * meff)
        return [w, -(K * up ** 1.5 + cn * w) / meff]

    def leave(t, y):
        return y[0]
    leave.terminal = True
    leave.direction = -1
    t_scale = (meff ** 2 / (K ** 2 * v0)) ** 0.2
    sol = solve_ivp(rhs, (0.0, 100 * t_scale), [1e-30, v0], method="LSODA", rtol=1e-10, atol=[1e-20, 1e-14],
                    events=leave, max_step=t_scale / 200)
    return -float(sol.y_events[0][0][1]) / v0
