"""Writing the specimen as a LAMMPS data file (``atom_style granular``, ``read_data``) and as the
generator's dump frame (in.generate's ``id type x y z radius mass``)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

__all__ = ["write_data", "write_dump"]


def write_data(path, box, positions, diameters, types, densities, ntypes: int = 3,
               mass_scale: float = 1.0, title: str = "liggghts-sinter specimen") -> None:
    """Write a data file for ``atom_style granular`` (``read_data``).

    Atoms lines: ``atom-ID atom-type diameter density x y z`` (SI). ``box``: edge L of the
    cube [0, L]^3 or ((xlo, xhi), (ylo, yhi), (zlo, zhi)). ``densities``: per atom, or a
    {type: density} mapping [kg/m^3]. ``mass_scale`` multiplies every density (time/mass
    scaling: the time step may grow by sqrt(mass_scale); quasi-static results keep their
    meaning while inertia stays small). ``ntypes`` = 3: 1 NiAl, 2 Al2O3, 3 walls (none here).
    """
    pos = np.asarray(positions, dtype=float)
    diameters, types = np.asarray(diameters, dtype=float), np.asarray(types, dtype=int)
    if isinstance(densities, dict):
        rho = np.array([densities[t] for t in types], dtype=float)
    else:
        rho = np.broadcast_to(np.asarray(densities, dtype=float), types.shape)
    bounds = [(0.0, float(box))] * 3 if np.ndim(box) == 0 else [tuple(map(float, b)) for b in box]
    if types.min() < 1 or types.max() > ntypes:
        raise ValueError(f"atom types must be in 1..{ntypes}")
    lines = [f"{title}", "", f"{len(pos)} atoms", f"{ntypes} atom types", ""]
    lines += [f"{lo:.17g} {hi:.17g} {a}lo {a}hi" for (lo, hi), a in zip(bounds, "xyz")]
    lines += ["", "Atoms", ""]
    lines += [f"{i + 1} {t} {dd:.17g} {rr * mass_scale:.17g} {x:.17g} {y:.17g} {z:.17g}"
              for i, (t, dd, rr, (x, y, z)) in enumerate(zip(types, diameters, rho, pos))]
    Path(path).write_text("\n".join(lines) + "\n")


def write_dump(path, step: int, box, atoms) -> None:
    """One ``dump custom`` frame as in.generate writes its specimen: ``atoms`` a DataFrame with
    type, x, y, z, radius, mass (SI; ids renumbered 1..N); ``box`` ((xlo, xhi), (ylo, yhi), (zlo, zhi))."""
    lines = ["ITEM: TIMESTEP", str(int(step)), "ITEM: NUMBER OF ATOMS", str(len(atoms)), "ITEM: BOX BOUNDS pp pp pp"]
    lines += [f"{lo:.16g} {hi:.16g}" for lo, hi in box]
    lines += ["ITEM: ATOMS id type x y z radius mass"]
    lines += [f"{k + 1} {a.type} {a.x:.16g} {a.y:.16g} {a.z:.16g} {a.radius:.16g} {a.mass:.16g}"
              for k, a in enumerate(atoms.itertuples())]
    Path(path).write_text("\n".join(lines) + "\n")
