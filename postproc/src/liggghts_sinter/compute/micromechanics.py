"""Micromechanical statistics of a DEM specimen (Nosewicz, Rojek et al., Materials 2019, Sec. 3.4).

Inputs are the DataFrames of :mod:`liggghts_sinter.readers`: ``contacts`` (one frame of the
contact ``dump local``, columns :data:`liggghts_sinter.pair_history.CONTACT_COLUMNS`: state 0
compaction / 1 sintering / 2 bond, neck a [m], pair = 100 min(type) + max(type)), ``atom_types``
(type by particle id; optional where the pair column decodes it) and ``radii`` (radius by id).
A contact dumped by two MPI ranks is counted once (:func:`unique_contacts`); contacts with walls
or with types outside ``phase_names`` are ignored. Pair types are labelled ``"<name_k>-<name_l>"``,
the like pairs first; results over all phase contacts are labelled ``"all"``.
"""
from __future__ import annotations

from itertools import combinations

import numpy as np
import pandas as pd

from ..contact_layout import STATE_CODES
from ..readers import require_columns

__all__ = [
    "PHASE_NAMES", "BOND_STATE", "NECK_BINS", "STRESS_COMPONENTS",
    "pair_labels", "unique_contacts", "contact_counts", "coordination_numbers",
    "normalized_neck", "mean_normalized_neck_by_pair", "equilibrium_fraction",
    "neck_histograms", "residual_stress_by_phase",
]

PHASE_NAMES = {1: "NiAl", 2: "Al2O3"}
BOND_STATE = STATE_CODES["BOND"]        # contact state after the end of sintering (a = a_max, Eq. 14)
NECK_BINS = np.linspace(0.0, 1.0, 21)   # a / r_min bins of Fig. 14
STRESS_COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")   # order of compute stress/atom


# --- helpers ---------------------------------------------------------------------------------

def pair_labels(phase_names=PHASE_NAMES) -> dict[tuple[int, int], str]:
    """{(type_k, type_l) with type_k <= type_l: label}, like pairs first, then mixed pairs."""
    types = list(phase_names)
    pairs = [(k, k) for k in types] + list(combinations(types, 2))
    return {(min(k, l), max(k, l)): f"{phase_names[k]}-{phase_names[l]}" for k, l in pairs}


def _by_id(values, column: str, source: str) -> pd.Series:
    """A Series indexed by particle id, from a Series or a DataFrame with ``id`` and ``column``."""
    if isinstance(values, pd.DataFrame):
        require_columns(values, ["id", column], source)
        values = values.set_index("id")[column]
    if not values.index.is_unique:
        raise ValueError(f"{source}: particle ids are not unique")
    return values


def _lookup(values: pd.Series, ids: np.ndarray, source: str) -> np.ndarray:
    """values[ids]; ValueError naming the ids that ``values`` does not have."""
    out = values.reindex(ids)
    if out.isna().any():
        missing = np.unique(ids[out.isna().to_numpy()])
        raise ValueError(f"{source}: no value for particle id(s) {', '.join(map(str, missing[:10]))}"
                         + (" ..." if len(missing) > 10 else ""))
    return out.to_numpy()


def _typed_contacts(contacts: pd.DataFrame, atom_types, phase_names, needs=()) -> pd.DataFrame:
    """Unique contacts between phase particles, with columns ``t1 <= t2`` (types) and ``pair_type``.

    Types from ``atom_types`` when given, else decoded from the ``pair`` column."""
    require_columns(contacts, ["id1", "id2", *needs, *(() if atom_types is not None else ("pair",))],
                    "contacts")
    c = unique_contacts(contacts)
    if atom_types is not None:
        types = _by_id(atom_types, "type", "atom_types")
        ta = _lookup(types, c.id1.to_numpy(), "atom_types").astype(int)
        tb = _lookup(types, c.id2.to_numpy(), "atom_types").astype(int)
    else:
        code = np.rint(c.pair.to_numpy(dtype=float)).astype(int)
        ta, tb = code // 100, code % 100
    c["t1"], c["t2"] = np.minimum(ta, tb), np.maximum(ta, tb)
    labels = pair_labels(phase_names)
    c["pair_type"] = [labels.get(k) for k in zip(c.t1, c.t2)]
    return c[c.pair_type.notna()].reset_index(drop=True)


def _per_pair(c: pd.DataFrame, values: pd.Series, func, phase_names) -> pd.Series:
    """func(values) for each pair type (NaN if no contact) and for all contacts ("all")."""
    out = {label: (func(values[c.pair_type == label]) if (c.pair_type == label).any() else np.nan)
           for label in pair_labels(phase_names).values()}
    out["all"] = func(values) if len(values) else np.nan
    return pd.Series(out, dtype=float)


# --- contacts --------------------------------------------------------------------------------

def unique_contacts(contacts: pd.DataFrame) -> pd.DataFrame:
    """One row per unordered id pair {id1, id2}, the first occurrence (a contact shared by two MPI
    ranks is dumped twice, as (i, j) and possibly as (j, i)). The index is reset."""
    require_columns(contacts, ["id1", "id2"], "contacts")
    i, j = contacts.id1.to_numpy(), contacts.id2.to_numpy()
    key = pd.DataFrame({"a": np.minimum(i, j), "b": np.maximum(i, j)})
    return contacts[~key.duplicated(keep="first").to_numpy()].reset_index(drop=True)


def contact_counts(contacts: pd.DataFrame, atom_types, phase_names=PHASE_NAMES) -> pd.Series:
    """Number of contacts N_c per pair type (Fig. 12a), e.g. NiAl-NiAl, Al2O3-Al2O3, NiAl-Al2O3.

    Unique contacts between particles of the phases in ``phase_names`` (walls ignored); every
    pair type is listed, 0 if it has no contact. The sum is N_c of Eq. (17)."""
    c = _typed_contacts(contacts, atom_types, phase_names)
    labels = list(pair_labels(phase_names).values())
    return c.pair_type.value_counts().reindex(labels, fill_value=0).astype(int).rename("contacts")


def coordination_numbers(contacts: pd.DataFrame, atom_types, phase_names=PHASE_NAMES) -> pd.Series:
    """Coordination numbers (Fig. 12b): ``"all"`` and one per phase.

    Eq. (17): n_c = 2 N_c / N_p, N_c the contacts between the N_p phase particles.
    Eq. (18), for any number of phases: n_c^k = (2 N_c^{k-k} + sum_{l != k} N_c^{k-l}) / N_p^k
    (each like contact counts for both its particles, a mixed one for one particle of phase k).
    N_p^k counts every particle of type k in ``atom_types``, with or without contacts; NaN for a
    phase without particles. Identity: sum_k N_p^k n_c^k = N_p n_c."""
    counts = contact_counts(contacts, atom_types, phase_names)
    types = _by_id(atom_types, "type", "atom_types")
    n_p = {k: int((types == k).sum()) for k in phase_names}
    labels = pair_labels(phase_names)
    ends = {k: 0 for k in phase_names}       # contact ends on particles of phase k
    for (k, l), label in labels.items():
        ends[k] += counts[label]
        ends[l] += counts[label]
    total_np = sum(n_p.values())
    out = {"all": 2 * counts.sum() / total_np if total_np else np.nan}
    out.update({phase_names[k]: ends[k] / n_p[k] if n_p[k] else np.nan for k in phase_names})
    return pd.Series(out, dtype=float, name="coordination")


def normalized_neck(contacts: pd.DataFrame, radii, atom_types=None, phase_names=PHASE_NAMES,
                    states=None) -> pd.DataFrame:
    """a / r_min per unique phase contact (Fig. 13, 14), r_min = min(r_i, r_j) as in Eq. (12)-(14).

    Returns columns id1, id2, pair_type, state (if dumped), neck [m], r_min [m], neck_over_rmin.
    ``states``: keep only contacts in these states (e.g. (1, 2): sintering necks and bonds;
    in this plugin a compaction contact, state 0, has the neck of Eq. 12 from its overlap,
    a0 = sqrt(r_min u / 2), the neck it would start sintering with). ``radii`` [m] by id."""
    needs = ["neck"] + (["state"] if states is not None else [])
    c = _typed_contacts(contacts, atom_types, phase_names, needs)
    if states is not None:
        c = c[c.state.isin(list(states))].reset_index(drop=True)
    r = _by_id(radii, "radius", "radii")
    r_min = np.minimum(_lookup(r, c.id1.to_numpy(), "radii"), _lookup(r, c.id2.to_numpy(), "radii"))
    out = c[["id1", "id2", "pair_type"] + (["state"] if "state" in c else []) + ["neck"]].copy()
    out["r_min"] = r_min
    out["neck_over_rmin"] = out.neck.to_numpy(dtype=float) / r_min
    out.attrs["units"] = {"neck": "m", "r_min": "m", "neck_over_rmin": "1"}
    return out


def mean_normalized_neck_by_pair(contacts: pd.DataFrame, radii, atom_types=None,
                                 phase_names=PHASE_NAMES, states=None) -> pd.Series:
    """Mean a / r_min per pair type and over all phase contacts ("all"), Fig. 13; NaN without contacts."""
    n = normalized_neck(contacts, radii, atom_types, phase_names, states)
    return _per_pair(n, n.neck_over_rmin, np.mean, phase_names).rename("mean_neck_over_rmin")


def equilibrium_fraction(contacts: pd.DataFrame, atom_types=None, phase_names=PHASE_NAMES,
                         bond_state: int = BOND_STATE) -> pd.Series:
    """Normalised number of equilibrium contacts (Fig. 15): per pair type and "all", contacts in
    state ``bond_state`` (2: cohesive bond after a reached a_max, Eq. 14) over all contacts of
    that type, whatever their state; NaN for a type without contacts."""
    c = _typed_contacts(contacts, atom_types, phase_names, ["state"])
    bonded = pd.Series(np.rint(c.state.to_numpy(dtype=float)) == bond_state)
    return _per_pair(c, bonded, np.mean, phase_names).rename("equilibrium_fraction")


def neck_histograms(contacts: pd.DataFrame, radii, atom_types=None, bins=NECK_BINS,
                    phase_names=PHASE_NAMES, states=None) -> pd.DataFrame:
    """Number of contacts per bin of a / r_min (Fig. 14): columns bin_lo, bin_hi, one per pair
    type and "all". Bins as numpy.histogram: [lo, hi), the last one [lo, hi]; values outside
    [bins[0], bins[-1]] are not counted, ``attrs["outside"]`` gives how many per column."""
    n = normalized_neck(contacts, radii, atom_types, phase_names, states)
    bins = np.asarray(bins, dtype=float)
    out = pd.DataFrame({"bin_lo": bins[:-1], "bin_hi": bins[1:]})
    outside = {}
    groups = {label: n.pair_type == label for label in pair_labels(phase_names).values()}
    groups["all"] = np.ones(len(n), bool)
    for label, mask in groups.items():
        x = n.neck_over_rmin.to_numpy()[np.asarray(mask)]
        out[label] = np.histogram(x, bins)[0]
        outside[label] = int(len(x) - out[label].sum())
    out.attrs["outside"] = outside
    return out


# --- stresses --------------------------------------------------------------------------------

def _stress_columns(atoms: pd.DataFrame, columns) -> list[str]:
    if columns is not None:
        columns = list(columns)
        if len(columns) != 6:
            raise ValueError(f"columns: need 6 stress columns (xx yy zz xy xz yz), got {len(columns)}")
        return columns
    named = [f"s{c}" for c in STRESS_COMPONENTS]
    if all(c in atoms for c in named):
        return named
    prefixes = {str(c).rsplit("[", 1)[0] for c in atoms.columns if str(c).startswith("c_") and str(c).endswith("[1]")}
    found = [p for p in sorted(prefixes) if all(f"{p}[{i}]" in atoms for i in range(1, 7))]
    if len(found) == 1:
        return [f"{found[0]}[{i}]" for i in range(1, 7)]
    require_columns(atoms, named, "atoms (or pass columns=)")   # raises, naming the missing columns
    return named


def residual_stress_by_phase(atoms: pd.DataFrame, phase_names=PHASE_NAMES, columns=None,
                             per_volume: bool = True, radius_column: str = "radius",
                             weighting: str = "volume") -> pd.DataFrame:
    """Average stress of each phase and of all phase particles (residual stresses).

    ``atoms``: a frame of ``dump custom`` with ``type``, the 6 components of
    ``compute stress/atom`` in its order xx yy zz xy xz yz (``columns``; default ``sxx .. syz``,
    else the single compute ``c_ID[1] .. c_ID[6]`` in the frame) and, for ``per_volume``, the
    radius [m].

    LIGGGHTS ``compute stress/atom`` (doc/compute_stress_atom.txt) gives stress * volume
    [Pa m^3] and is the *negative* of the per-atom pressure tensor. With ``per_volume`` (default)
    the result is in Pa: ``weighting="volume"`` (default) gives the phase average
    sum(S_i) / sum(V_i) with V_i = 4/3 pi r_i^3 (the volume average of the stress over the phase,
    so that the phases of a free specimen balance: sum_p V_p sigma_p = 0);
    ``weighting="particle"`` the arithmetic mean of the particles' S_i / V_i. Without
    ``per_volume``: the mean of S_i [Pa m^3]. Sign convention (that of the compute, kept here):
    tension positive, compression negative; ``hydrostatic`` = (xx + yy + zz) / 3 = -p.

    Returns a DataFrame indexed by phase name and "all": columns xx, yy, zz, xy, xz, yz,
    hydrostatic (Pa, or Pa m^3 without ``per_volume``) and count (particles)."""
    if weighting not in ("volume", "particle"):
        raise ValueError(f"weighting must be 'volume' or 'particle', got {weighting!r}")
    cols = _stress_columns(atoms, columns)
    require_columns(atoms, ["type", *cols, *([radius_column] if per_volume else [])], "atoms")
    S = atoms[cols].to_numpy(dtype=float)
    vol = 4.0 / 3.0 * np.pi * atoms[radius_column].to_numpy(dtype=float) ** 3 if per_volume else None
    t = atoms.type.to_numpy()
    groups = {name: t == k for k, name in phase_names.items()}
    groups["all"] = np.isin(t, list(phase_names))
    rows = {}
    for name, m in groups.items():
        if not per_volume:
            avg = S[m].mean(axis=0)
        elif weighting == "volume":
            avg = S[m].sum(axis=0) / vol[m].sum() if m.any() else np.full(6, np.nan)
        else:
            avg = (S[m] / vol[m, None]).mean(axis=0)
        rows[name] = dict(zip(STRESS_COMPONENTS, avg))
    out = pd.DataFrame(rows).T[list(STRESS_COMPONENTS)]
    out["hydrostatic"] = out[["xx", "yy", "zz"]].mean(axis=1)
    out["count"] = [int(m.sum()) for m in groups.values()]
    unit = "Pa" if per_volume else "Pa m^3"
    out.attrs["units"] = {c: unit for c in (*STRESS_COMPONENTS, "hydrostatic")}
    return out
