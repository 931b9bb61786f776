"""Export of one dump snapshot to legacy-ASCII VTK PolyData files that ParaView (and OVITO) open.

* ``particles_<step>.vtk``: one vertex per particle; point data id, type (phase: 1 NiAl,
  2 Al2O3), radius [m], velocity [m/s], force [N], the six stress components sxx .. syz and the
  hydrostatic stress [Pa] (``compute stress/atom`` divided by the particle volume 4/3 pi r^3,
  tension positive) and the same as a symmetric tensor ``stress``. Use a Glyph filter
  (sphere, scale by ``radius``, factor 2) to draw the spheres.
* ``contacts_<step>.vtk``: the particle centres as points (point data id, type, radius) and
  one line cell per unique contact between them; cell data pair (code 100 min(type) + max(type)),
  pair_index (0 NiAl-NiAl, 1 Al2O3-Al2O3, 2 NiAl-Al2O3, -1 other), state (0 compaction,
  1 sintering, 2 bond), neck [m], neck_over_rmin, force [N] (|f| of the contact), periodic.
  Contacts across the periodic boundary (flag or centre distance > half the box) would be drawn
  through the whole box and are left out (their number is in the file's title line).

Written without a VTK library (format: "VTK User's Guide", simple legacy formats, version 3.0).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from .compute import micromechanics as mm
from .readers import require_columns

__all__ = ["write_particles_vtk", "write_contacts_vtk", "export_snapshot"]


def _fmt(values: np.ndarray, per_line: int = 9, fmt="%.9g") -> str:
    flat = np.asarray(values).ravel()
    lines = []
    for i in range(0, len(flat), per_line):
        lines.append(" ".join(fmt % v for v in flat[i:i + per_line]))
    return "\n".join(lines)


def _ints(values) -> str:
    return _fmt(np.asarray(values, dtype=np.int64), 12, "%d")


def _scalar(name: str, values, kind="double") -> str:
    body = _ints(values) if kind == "int" else _fmt(np.asarray(values, dtype=float))
    return f"SCALARS {name} {kind} 1\nLOOKUP_TABLE default\n{body}\n"


def _vectors(name: str, values) -> str:
    return f"VECTORS {name} double\n{_fmt(np.asarray(values, dtype=float), 3)}\n"


def _header(title: str, points: np.ndarray) -> str:
    title = title.replace("\n", " ")[:250]
    return (f"# vtk DataFile Version 3.0\n{title}\nASCII\nDATASET POLYDATA\n"
            f"POINTS {len(points)} double\n{_fmt(points, 3)}\n")


def _stress_pa(atoms: pd.DataFrame) -> np.ndarray | None:
    try:
        cols = mm._stress_columns(atoms, None)
    except ValueError:
        return None
    vol = 4.0 / 3.0 * np.pi * atoms.radius.to_numpy(dtype=float) ** 3
    return atoms[cols].to_numpy(dtype=float) / vol[:, None]


def write_particles_vtk(path, atoms: pd.DataFrame, title: str = "particles") -> Path:
    """Particles (sorted by id) as VTK vertices with their point data; returns the path."""
    require_columns(atoms, ["id", "type", "x", "y", "z", "radius"], "particles")
    a = atoms.sort_values("id").reset_index(drop=True)
    n = len(a)
    pts = a[["x", "y", "z"]].to_numpy(dtype=float)
    parts = [_header(title, pts),
             f"VERTICES {n} {2 * n}\n" + "\n".join(f"1 {i}" for i in range(n)) + "\n",
             f"POINT_DATA {n}\n", _scalar("id", a.id, "int"), _scalar("type", a.type, "int"),
             _scalar("radius", a.radius)]
    for name, cols in (("velocity", ["vx", "vy", "vz"]), ("force", ["fx", "fy", "fz"])):
        if all(c in a for c in cols):
            parts.append(_vectors(name, a[cols].to_numpy()))
    s = _stress_pa(a)
    if s is not None:
        for k, comp in enumerate(mm.STRESS_COMPONENTS):
            parts.append(_scalar(f"s{comp}", s[:, k]))
        parts.append(_scalar("hydrostatic", s[:, :3].mean(axis=1)))
        xx, yy, zz, xy, xz, yz = s.T
        tensor = np.stack([xx, xy, xz, xy, yy, yz, xz, yz, zz], axis=1)
        parts.append("TENSORS stress double\n" + "\n".join(
            _fmt(t, 3) for t in tensor) + "\n")
    path = Path(path)
    path.write_text("".join(parts))
    return path


def write_contacts_vtk(path, atoms: pd.DataFrame, contacts: pd.DataFrame, box: dict | None = None,
                       title: str = "contacts", phase_names=mm.PHASE_NAMES) -> tuple[Path, int, int]:
    """Contacts as VTK lines between particle centres (points = particles sorted by id).

    Duplicates (a contact dumped by two ranks) are written once; contacts across the periodic
    boundary are left out. Returns (path, lines written, contacts left out as periodic)."""
    require_columns(atoms, ["id", "type", "x", "y", "z", "radius"], "particles")
    require_columns(contacts, ["id1", "id2"], "contacts")
    a = atoms.sort_values("id").reset_index(drop=True)
    index = pd.Series(np.arange(len(a)), index=a.id.to_numpy())
    c = mm.unique_contacts(contacts)
    i = index.reindex(c.id1.to_numpy()).to_numpy()
    j = index.reindex(c.id2.to_numpy()).to_numpy()
    if np.isnan(i).any() or np.isnan(j).any():
        raise ValueError("contacts: a contact refers to a particle id not in the particle dump")
    i, j = i.astype(np.int64), j.astype(np.int64)
    pts = a[["x", "y", "z"]].to_numpy(dtype=float)
    across = np.zeros(len(c), bool)
    if "periodic" in c:
        across |= c.periodic.to_numpy() != 0
    if box is not None:
        half = np.array([(box[k + "hi"] - box[k + "lo"]) / 2 for k in "xyz"])
        across |= np.any(np.abs(pts[j] - pts[i]) > half, axis=1)
    keep = ~across
    c, i, j = c[keep].reset_index(drop=True), i[keep], j[keep]
    m = len(c)
    types = a.type.to_numpy()
    t1, t2 = np.minimum(types[i], types[j]), np.maximum(types[i], types[j])
    order = {k: n for n, k in enumerate(mm.pair_labels(phase_names))}
    pair_index = np.array([order.get((x, y), -1) for x, y in zip(t1, t2)], dtype=np.int64)
    r = a.radius.to_numpy(dtype=float)
    parts = [_header(f"{title}; {int(across.sum())} periodic contacts left out", pts)]
    if m:
        conn = np.stack([np.full(m, 2), i, j], axis=1)
        parts.append(f"LINES {m} {3 * m}\n" + "\n".join(" ".join(map(str, row)) for row in conn) + "\n")
    parts += [f"POINT_DATA {len(a)}\n", _scalar("id", a.id, "int"), _scalar("type", a.type, "int"),
              _scalar("radius", r)]
    if m:
        parts += [f"CELL_DATA {m}\n", _scalar("pair", 100 * t1 + t2, "int"), _scalar("pair_index", pair_index, "int")]
        if "state" in c:
            parts.append(_scalar("state", np.rint(c.state.to_numpy(dtype=float)), "int"))
        if "neck" in c:
            neck = c.neck.to_numpy(dtype=float)
            parts += [_scalar("neck", neck), _scalar("neck_over_rmin", neck / np.minimum(r[i], r[j]))]
        if all(k in c for k in ("fx", "fy", "fz")):
            parts.append(_scalar("force", np.linalg.norm(c[["fx", "fy", "fz"]].to_numpy(dtype=float), axis=1)))
        if "periodic" in c:
            parts.append(_scalar("periodic", c.periodic, "int"))
    path = Path(path)
    path.write_text("".join(parts))
    return path, m, int(across.sum())


def export_snapshot(out_dir, step: int, box: dict, atoms: pd.DataFrame, contacts: pd.DataFrame,
                    phase_names=mm.PHASE_NAMES) -> dict:
    """Write ``out_dir/particles_<step>.vtk`` and ``out_dir/contacts_<step>.vtk``; returns
    {particles, contacts (paths), n_particles, n_lines, n_periodic}."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    p = write_particles_vtk(out / f"particles_{step}.vtk", atoms, f"liggghts-sinter particles, step {step}")
    c, m, skipped = write_contacts_vtk(out / f"contacts_{step}.vtk", atoms, contacts, box,
                                       f"liggghts-sinter contacts, step {step}", phase_names)
    return {"particles": p, "contacts": c, "n_particles": len(atoms), "n_lines": m, "n_periodic": skipped}
