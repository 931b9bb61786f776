"""Material tables: one TOML file per material system (``examples/materials/*.toml``).

:func:`load` reads and validates a table (``ValueError`` naming the file, section and key of
the first problem); :class:`MaterialTable` gives per-type values and the pair matrices of the
sinter contact model, mixed pairs resolved (:meth:`MaterialTable.pair`); :func:`write_include`
writes the LIGGGHTS include (``liggghts-sinter materials FILE.toml --out FILE.in``) whose
constants are ``index`` variables (``-var NAME VALUE`` overrides them: ``E_NAME``, ``nu_NAME``,
``KEY_IJ`` per sintering constant and type pair, ``mat_density``, ``mat_expansion``, ...).
Sections ``[sintering]``, ``[contact]``, ``[types.NAME]``, ``[pairs.A-B]``; ``from = "OTHER.toml"``
takes the keys a section leaves out from another table. The format: docs/materials.md.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import get_args

from . import schema

# sintering constants of a pair: key -> (LIGGGHTS property, fix ID, unit, meaning); their types and
# ranges (those of the C++ headers) are the schema's (schema.ParticleType, schema.SINTER_SPECS)
SINTER_KEYS = {
    "Omega": ("sinterAtomicVolume", "s_Omega", "m^3", "mean atomic volume"),
    "D0": ("sinterDiffusionPrefactor", "s_D0", "m^2/s", "grain boundary diffusion prefactor D0gb"),
    "dH": ("sinterActivationEnthalpy", "s_dH", "J/mol", "activation enthalpy of grain boundary diffusion"),
    "delta": ("sinterBoundaryWidth", "s_delta", "m", "grain boundary width"),
    "gamma": ("sinterSurfaceEnergy", "s_gamma", "J/m^2", "surface energy"),
    "psi": ("sinterDihedralAngle", "s_psi", "deg", "dihedral angle"),
    "Tact": ("sinterActivationTemperature", "s_Tact", "K", "activation temperature"),
    "drive": ("sinterDrivingForce", "s_drive", "-", "Eq. (11) driving force on/off"),
}
# per-type constants: key -> (unit, meaning)
TYPE_KEYS = {
    "E": ("Pa", "Young's modulus"),
    "nu": ("-", "Poisson's ratio"),
    "density": ("kg/m^3", "theoretical density at room temperature"),
    "expansion": ("1/K", "linear thermal expansion coefficient"),
}
# contact constants: key -> (unit, meaning)
CONTACT_KEYS = {
    "restitution": ("-", "coefficient of restitution (A4)"),
    "friction": ("-", "particle-particle friction coefficient (A5)"),
    "wall_friction": ("-", "particle-wall friction coefficient (A5)"),
}
MIXING_RULES = get_args(schema.MaterialSintering.model_fields["mixing"].annotation)   # the schema's choices
NAME_PATTERN = re.compile(r"[A-Za-z][A-Za-z0-9_]*$")    # a LIGGGHTS variable-name suffix
MAX_TYPES = schema.MAX_TYPES     # pair variables are KEY_IJ with one digit per type



@dataclass(frozen=True)
class AtomType:
    id: int
    name: str
    kind: str                 # "particle" or "wall"
    values: dict              # TYPE_KEYS and, for particles, SINTER_KEYS (its like pair)

    @property
    def is_wall(self) -> bool:
        return self.kind == "wall"


@dataclass
class MaterialTable:
    path: Path
    types: list               # AtomType, ordered by id (1..N)
    contact: dict             # CONTACT_KEYS
    neck_floor: float
    mixing: str
    pairs: dict = field(default_factory=dict)    # (i, j), i < j particle ids -> explicit values

    @property
    def ntypes(self) -> int:
        return len(self.types)

    @property
    def particle_types(self) -> list:
        return [t for t in self.types if not t.is_wall]

    def type(self, key) -> AtomType:
        """An atom type by id or name."""
        for t in self.types:
            if key in (t.id, t.name):
                return t
        raise KeyError(f"{self.path}: no atom type {key!r} (types: {', '.join(t.name for t in self.types)})")

    def per_type(self, key: str) -> list[float]:
        """``key`` of every type in type order; walls: 0 for ``expansion`` (they do not expand)."""
        return [0.0 if t.is_wall and key == "expansion" else t.values[key] for t in self.types]

    def pair(self, key: str, a, b) -> float:
        """Sintering constant ``key`` (SINTER_KEYS) of the pair of types a, b (ids or names).

        Like pair: the type's value. Two particle types: the [pairs] entry, else the mixing
        rule (A22). A pair with a wall never sinters (A7) but LIGGGHTS needs a valid entry: it
        takes the first particle type's like-pair value (A23)."""
        ta, tb = self.type(a), self.type(b)
        if ta.is_wall or tb.is_wall:
            return self.particle_types[0].values[key]
        if ta.id == tb.id:
            return ta.values[key]
        explicit = self.pairs.get((min(ta.id, tb.id), max(ta.id, tb.id)), {})
        if key in explicit:
            return explicit[key]
        return _mix(key, ta.values[key], tb.values[key])

    def contact_value(self, key: str, a, b) -> float:
        """Restitution or friction of the pair a, b: its [pairs] entry, else [contact] (friction:
        ``wall_friction`` when a wall takes part)."""
        ta, tb = self.type(a), self.type(b)
        explicit = self.pairs.get((min(ta.id, tb.id), max(ta.id, tb.id)), {})
        if key in explicit:
            return explicit[key]
        if key == "friction" and (ta.is_wall or tb.is_wall):
            return self.contact["wall_friction"]
        return self.contact[key]

    def effective_modulus(self, a, b) -> float:
        """Ē of Eq. (2): 1 / ((1 - nu_a^2)/E_a + (1 - nu_b^2)/E_b) [Pa] (A10)."""
        ta, tb = self.type(a), self.type(b)
        return 1.0 / sum((1 - t.values["nu"] ** 2) / t.values["E"] for t in (ta, tb))


def _mix(key: str, x: float, y: float) -> float:
    """The arithmetic mixing rule (A22): mean of the like pairs; drive only if both are driven."""
    return min(x, y) if key == "drive" else 0.5 * (x + y)


# --- loading and validation ------------------------------------------------------------------

def _table(path, section: str, table) -> dict:
    if not isinstance(table, dict):
        raise ValueError(f"{path}: [{section}] must be a table of keys")
    return table


def _meaning(key: str) -> str:
    for table in (TYPE_KEYS, CONTACT_KEYS):
        if key in table:
            return f"{table[key][1]}, {table[key][0]}"
    if key in SINTER_KEYS:
        return f"{SINTER_KEYS[key][3]}, {SINTER_KEYS[key][2]}"
    return {"id": "atom type number 1..N", "mixing": f"one of {', '.join(MIXING_RULES)}",
            "neck_floor": "smallest neck a/r_min (A1)"}.get(key, key)


def _validate(path, section: str, model, table) -> dict:
    meanings = {k: _meaning(k) for k in model.model_fields}
    return schema.validate(path, f"[{section}]", model, table, meanings)


def _read(path: Path) -> dict:
    return schema.read_toml(path, "material table")


def _resolve_from(path: Path, data: dict, seen: tuple) -> dict:
    """Sections [sintering], [contact] and [types.NAME] may say ``from = "OTHER.toml"`` (relative
    to this file): the keys they do not give come from the same section of that table (which
    must itself be valid), so a constant shared by two systems is typed once."""
    def base(section: str, table: dict, lookup) -> dict:
        if not isinstance(table, dict) or "from" not in table:
            return table
        ref = table["from"]
        src = path.parent / ref if isinstance(ref, str) else None
        if src is None or src.resolve() in seen:
            raise ValueError(f"{path}: [{section}] from = {ref!r}: must name another table (no cycles)")
        try:
            load(src, seen)
        except ValueError as exc:
            raise ValueError(f"{path}: [{section}] from = {ref!r}: {exc}") from None
        other = lookup(_resolve_from(src, _read(src), seen + (src.resolve(),)))
        if other is None:
            raise ValueError(f"{path}: [{section}] from = {ref!r}: {src} has no [{section}]")
        return {**other, **{k: v for k, v in table.items() if k != "from"}}

    out = dict(data)
    for name in ("sintering", "contact"):
        if name in out:
            out[name] = base(name, out[name], lambda d, n=name: d.get(n))
    if isinstance(out.get("types"), dict):
        out["types"] = {n: base(f"types.{n}", t, lambda d, n=n: d.get("types", {}).get(n))
                        for n, t in out["types"].items()}
    return out


def load(path, _seen: tuple = ()) -> MaterialTable:
    """Read and validate a material table; ValueError ``FILE: [section] key: problem`` otherwise."""
    path = Path(path)
    seen = _seen + (path.resolve(),)
    data = _resolve_from(path, _read(path), seen)
    for section in data:
        if section not in ("sintering", "contact", "types", "pairs"):
            raise ValueError(f"{path}: unknown section [{section}] (known: sintering, contact, types, pairs)")
    for section in ("sintering", "contact", "types"):
        if section not in data:
            raise ValueError(f"{path}: missing section [{section}]")

    sint = _validate(path, "sintering", schema.MaterialSintering, data["sintering"])
    neck_floor = sint["neck_floor"]
    contact = _validate(path, "contact", schema.MaterialContact, data["contact"])

    types = []
    if not _table(path, "types", data["types"]):
        raise ValueError(f"{path}: [types] needs at least one [types.NAME] table")
    for name, entry in data["types"].items():
        section = f"types.{name}"
        if not NAME_PATTERN.match(name):
            raise ValueError(f"{path}: [{section}] type name must be letters, digits, underscores, "
                             "starting with a letter (it names LIGGGHTS variables)")
        kind = _table(path, section, entry).get("kind", "particle")
        if kind not in ("particle", "wall"):
            raise ValueError(f"{path}: [{section}] kind = {kind!r}: must be 'particle' or 'wall'")
        values = _validate(path, section, schema.WallType if kind == "wall" else schema.ParticleType, entry)
        tid = values.pop("id")
        values.pop("kind", None)
        types.append(AtomType(tid, name, kind, values))
    types.sort(key=lambda t: t.id)
    ids = [t.id for t in types]
    if ids != list(range(1, len(types) + 1)):
        raise ValueError(f"{path}: [types] ids must be 1..{len(types)}, each once (got {sorted(ids)})")
    if len(types) > MAX_TYPES:
        raise ValueError(f"{path}: [types] at most {MAX_TYPES} atom types (got {len(types)})")
    if all(t.is_wall for t in types):
        raise ValueError(f"{path}: [types] needs at least one particle type (kind = 'particle')")
    by_name = {t.name: t for t in types}

    pairs = {}
    for label, entry in _table(path, "pairs", data.get("pairs", {})).items():
        section = f"pairs.{label}"
        names = label.split("-")
        if len(names) != 2:
            raise ValueError(f"{path}: [{section}] name a pair as TYPE-TYPE, e.g. NiAl-Al2O3")
        for n in names:
            if n not in by_name:
                raise ValueError(f"{path}: [{section}] unknown type {n!r} (types: {', '.join(by_name)})")
        ta, tb = (by_name[n] for n in names)
        if ta.id == tb.id:
            raise ValueError(f"{path}: [{section}] a like pair takes its values from [types.{ta.name}]")
        if ta.is_wall or tb.is_wall:
            raise ValueError(f"{path}: [{section}] pairs with a wall type have no entry: they never sinter (A7) "
                             "and take friction from [contact] wall_friction")
        key = (min(ta.id, tb.id), max(ta.id, tb.id))
        values = _validate(path, section, schema.PairEntry, entry)
        if key in pairs:
            other = pairs[key]
            diff = [k for k in set(values) | set(other[1]) if values.get(k) != other[1].get(k)]
            what = f"asymmetric: {', '.join(sorted(diff))} differ" if diff else "the same pair twice"
            raise ValueError(f"{path}: [{section}] and [pairs.{other[0]}] are one pair ({what}); give it once")
        pairs[key] = (label, values)

    particles = [t for t in types if not t.is_wall]
    if sint["mixing"] == "none":
        for i, ta in enumerate(particles):
            for tb in particles[i + 1:]:
                entry = pairs.get((ta.id, tb.id))
                missing = [k for k in SINTER_KEYS if entry is None or k not in entry[1]]
                if missing:
                    where = f"[pairs.{entry[0]}]" if entry else f"[pairs.{ta.name}-{tb.name}]"
                    raise ValueError(f"{path}: {where} missing key {missing[0]!r} ({_meaning(missing[0])}): "
                                     "the pair can touch, and [sintering] mixing = 'none' gives no rule")
    return MaterialTable(path, types, contact, neck_floor, sint["mixing"],
                         {k: v for k, (_, v) in pairs.items()})


# --- the LIGGGHTS include --------------------------------------------------------------------

def _fmt(x: float) -> str:
    """Shortest text that reads back as exactly x (so the include carries the table's values)."""
    if float(x).is_integer() and abs(x) < 1e6:
        return str(int(x))
    text = f"{x:g}" if float(f"{x:g}") == x else repr(float(x))
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m[1] == "-" else "") + m[2], text)   # 1.83e+11 -> 1.83e11


def _matrix_lines(fix_id: str, prop: str, n: int, cells) -> str:
    rows = "  ".join(" ".join(cells[i][j] for j in range(n)) for i in range(n))
    return f"fix {fix_id} all property/global {prop} peratomtypepair {n} &\n    {rows}\n"


def include_text(table: MaterialTable, source: str | None = None) -> str:
    """The LIGGGHTS include for ``table`` (see the module doc for its variables)."""
    n = table.ntypes
    types = table.types
    first = table.particle_types[0].id
    src = source or str(table.path)
    out = [f"# Material system {Path(src).name}: generated by `liggghts-sinter materials {src}`; do not edit.\n",
           f"# Atom types: {', '.join(f'{t.id} = {t.name}' + (' (wall)' if t.is_wall else '') for t in types)}.\n",
           "# Every value is an index variable: -var NAME VALUE (or a definition before this include) overrides it.\n",
           "# Pairs with a wall never sinter (A7); their sintering entries repeat the like pair of type "
           f"{first} (A23).\n\n",
           "# --- elastic, damping, friction (Eq. 1-3)\n"]
    for key, (unit, meaning) in (("E", TYPE_KEYS["E"]), ("nu", TYPE_KEYS["nu"])):
        for t in types:
            out.append(f"variable {key}_{t.name} index {_fmt(t.values[key])}    # {meaning} [{unit}]\n")
    out.append(f"variable e_rest index {_fmt(table.contact['restitution'])}    # coefficient of restitution (A4)\n")
    out.append(f"variable mu_pp index {_fmt(table.contact['friction'])}    # particle-particle friction (A5)\n")
    out.append(f"variable mu_pw index {_fmt(table.contact['wall_friction'])}    # particle-wall friction (A5)\n")
    contact_cells = {}
    for key, var, default in (("restitution", "e", lambda a, b: "e_rest"),
                              ("friction", "mu", lambda a, b: "mu_pw" if a.is_wall or b.is_wall else "mu_pp")):
        cells = [[f"${{{default(a, b)}}}" for b in types] for a in types]
        for (i, j), values in sorted(table.pairs.items()):
            if key in values:
                out.append(f"variable {var}_{i}{j} index {_fmt(values[key])}    # pair {i}-{j}\n")
                cells[i - 1][j - 1] = cells[j - 1][i - 1] = f"${{{var}_{i}{j}}}"
        contact_cells[key] = cells
    out.append("\nhard_particles yes\n")
    out.append("fix m_E   all property/global youngsModulus peratomtype "
               + " ".join(f"${{E_{t.name}}}" for t in types) + "\n")
    out.append("fix m_nu  all property/global poissonsRatio peratomtype "
               + " ".join(f"${{nu_{t.name}}}" for t in types) + "\n")
    out.append(_matrix_lines("m_e  ", "coefficientRestitution", n, contact_cells["restitution"]))
    out.append(_matrix_lines("m_mu ", "coefficientFriction", n, contact_cells["friction"]))

    out.append("\n# --- sintering constants per pair of particle types I <= J (KEY_IJ)\n")
    particles = table.particle_types
    for key, (prop, fix_id, unit, meaning) in SINTER_KEYS.items():
        for a_i, a in enumerate(particles):
            for b in particles[a_i:]:
                how = ("like pair" if a.id == b.id else
                       "[pairs] entry" if key in table.pairs.get((a.id, b.id), {}) else f"{table.mixing} mixing (A22)")
                out.append(f"variable {key}_{a.id}{b.id} index {_fmt(table.pair(key, a.id, b.id))}"
                           f"    # {meaning} [{unit}], {a.name}-{b.name}: {how}\n")
    out.append(f"variable neck_floor index {_fmt(table.neck_floor)}    # smallest neck a/r_min (A1)\n\n")

    def var(key, a, b):
        if a.is_wall or b.is_wall:
            a = b = table.type(first)
        i, j = sorted((a.id, b.id))
        return f"${{{key}_{i}{j}}}"

    for key, (prop, fix_id, _, _) in SINTER_KEYS.items():
        out.append(_matrix_lines(fix_id, prop, n, [[var(key, a, b) for b in types] for a in types]))
    out.append(_matrix_lines("s_floor", "sinterNeckFloor", n, [["${neck_floor}"] * n for _ in types]))

    out.append("\n# --- for the scripts: per-type lists in type order (index variables: -var mat_density \"...\" overrides)\n")
    out.append(f"variable mat_ntypes string {n}\n")
    out.append(f'variable mat_density index "{" ".join(_fmt(x) for x in table.per_type("density"))}"'
               "    # theoretical density [kg/m^3]\n")
    out.append(f'variable mat_expansion index "{" ".join(_fmt(x) for x in table.per_type("expansion"))}"'
               "    # linear expansion coefficient [1/K], 0 for walls\n")
    for t in types:
        out.append(f"variable mat_name_{t.id} string {t.name}\n")
    out.append(f'variable {PARTICLE_TYPES_VARIABLE} string "{" ".join(str(t.id) for t in particles)}"'
               "    # the particle (not wall) types\n")
    return "".join(out)


PARTICLE_TYPES_VARIABLE = "mat_particle_types"
_INCLUDE_NAME = re.compile(r"^variable\s+mat_name_(\d+)\s+string\s+(\S+)", re.M)
_INCLUDE_PARTICLES = re.compile(rf'^variable\s+{PARTICLE_TYPES_VARIABLE}\s+string\s+"([\d ]*)"', re.M)
_INCLUDE_TYPES_COMMENT = re.compile(r"^# Atom types: (.*)\.$", re.M)    # includes written before the variable


def include_phase_names(path) -> dict[int, str]:
    """{type: name} of the particle types of an include written by :func:`write_include` (walls
    left out), read from its ``mat_name_K`` and ``mat_particle_types`` lines; ``ValueError`` when
    the file is not such an include."""
    text = Path(path).read_text(errors="replace")
    names = {int(k): v for k, v in _INCLUDE_NAME.findall(text)}
    m = _INCLUDE_PARTICLES.search(text)
    if m:
        particles = {int(k) for k in m.group(1).split()}
    else:
        c = _INCLUDE_TYPES_COMMENT.search(text)
        particles = ({int(e.split("=")[0]) for e in c.group(1).split(", ") if not e.endswith("(wall)")}
                     if c else set(names))
    out = {k: names[k] for k in sorted(particles) if k in names}
    if not out:
        raise ValueError(f"{path}: no particle types (mat_name_K lines) found: not an include of "
                         "`liggghts-sinter materials`")
    return out


def write_include(table_path, out_path) -> MaterialTable:
    """Validate ``table_path`` and write its LIGGGHTS include to ``out_path``; returns the table."""
    table = load(table_path)
    out = Path(out_path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(include_text(table))
    return table
