"""Two-particle LIGGGHTS runs for the contact-law tests: one input script, parametrised."""
from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from harness import header, material_table, materials, run_liggghts
from liggghts_sinter.pair_history import CONTACT_COLUMNS, read_pair_history

# `dump local` of every column of `compute pair/gran/local id history` (contact_layout.json)
CONTACT_DUMP_COLUMNS = " ".join(f"c_cpgl[{k}]" for k in range(1, len(CONTACT_COLUMNS) + 1))
CONTACT_DUMP_FORMAT = " ".join(["%.16g"] * len(CONTACT_COLUMNS))


MASS_SCALE = 1e10       # keeps 1e-5 s steps stable (time/mass scaling, A9)
NIAL_DENSITY = material_table().type("NiAl").values["density"]


@dataclass
class TwoParticle:
    type1: int = 1
    type2: int = 1
    r1: float = 2e-6
    r2: float = 2e-6
    density: float = NIAL_DENSITY * MASS_SCALE    # both particles (the law's masses are m_eff)
    u0_ratio: float = 2e-3            # initial overlap / r_min
    program: str = "start 1673.15 hold 1e9"
    expansion: str = ""
    load: float = 0.0                 # compressive force on each particle [N]
    tension: float = 0.0              # tensile force on each particle [N], from step `tension_from`
    tension_from: int = 0
    dt: float = 1e-5
    steps: int = 10000
    every: int = 100
    drift: float = 0.0                # common x velocity [m/s] (to cross processor boundaries)
    boundary: str = "f f f"
    box: float = 1e-5
    system: str = "nial_al2o3"        # examples/materials/SYSTEM.toml

    @property
    def u0(self) -> float:
        return self.u0_ratio * min(self.r1, self.r2)

    def script(self) -> str:
        d = self.r1 + self.r2 - self.u0
        x0 = -0.5 * self.box if self.drift else 0.0
        s = header(box=self.box, boundary=self.boundary, ntypes=material_table(self.system).ntypes)
        s += materials(self.system)
        s += f"""pair_style gran model sinter tangential history
pair_coeff * *
create_atoms {self.type1} single {x0} 0 {-d / 2} units box
create_atoms {self.type2} single {x0} 0 {d / 2} units box
set atom 1 diameter {2 * self.r1} density {self.density}
set atom 2 diameter {2 * self.r2} density {self.density}
group g1 id 1
group g2 id 2
velocity all set {self.drift} 0 0 units box
fix temp all sinter/temperature {self.program} {self.expansion}
fix integr all nve/sphere
timestep {self.dt}
compute cpgl all pair/gran/local id history
thermo_style custom step time f_temp
thermo {max(self.steps // 10, 1)}
dump dp all custom {self.every} particles.dump id type x y z radius mass fx fy fz
dump_modify dp sort id format "%d %d %.16g %.16g %.16g %.16g %.16g %.16g %.16g %.16g"
dump dl all local {self.every} contacts.dump {CONTACT_DUMP_COLUMNS}
dump_modify dl format "{CONTACT_DUMP_FORMAT}"
"""
        if self.load:
            s += f"fix load1 g1 addforce 0 0 {self.load}\nfix load2 g2 addforce 0 0 {-self.load}\n"
        if self.tension:
            s += f"run {self.tension_from}\n"
            if self.load:
                s += "unfix load1\nunfix load2\n"
            s += f"fix pull1 g1 addforce 0 0 {-self.tension}\nfix pull2 g2 addforce 0 0 {self.tension}\n"
            s += f"run {self.steps - self.tension_from}\n"
        else:
            s += f"run {self.steps}\n"
        return s

    def run(self, folder, nprocs: int = 1, variables: dict | None = None, **kw):
        run_liggghts(self.script(), folder, nprocs=nprocs, variables=variables, **kw)
        return history(folder, self.dt)


def history(folder, dt: float) -> pd.DataFrame:
    return read_pair_history(folder, dt)
