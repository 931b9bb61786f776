"""Readers for LIGGGHTS/LAMMPS text output: log files, ``dump custom`` and ``dump local``.

All readers return pandas DataFrames. Malformed input raises :class:`ReadError`,
whose message names the file and the 1-based line. A file cut short (a crashed
run) is read up to its last complete block or frame, and a
:class:`TruncatedWarning` says what was dropped.

Units in ``df.attrs["units"]`` assume LIGGGHTS ``units si``.
"""

from __future__ import annotations

import os
import warnings
from collections.abc import Iterable, Iterator

import numpy as np
import pandas as pd

__all__ = [
    "UNITS",
    "ReadError",
    "TruncatedWarning",
    "require_columns",
    "read_log",
    "read_thermo",
    "read_dump",
    "read_dump_frames",
    "read_dump_last",
    "read_dump_local",
    "read_dump_local_frames",
    "read_dump_local_last",
]

#: SI units of common column names (thermo keywords and dump attributes).
UNITS: dict[str, str] = {
    "Step": "1", "Atoms": "1", "Time": "s", "Dt": "s",
    "KinEng": "J", "Volume": "m^3",
    "x": "m", "y": "m", "z": "m", "xu": "m", "yu": "m", "zu": "m",
    "radius": "m", "diameter": "m",
    "vx": "m/s", "vy": "m/s", "vz": "m/s",
    "fx": "N", "fy": "N", "fz": "N",
    "omegax": "rad/s", "omegay": "rad/s", "omegaz": "rad/s",
    "tqx": "N m", "tqy": "N m", "tqz": "N m",
    "mass": "kg", "density": "kg/m^3",
}

# Thermo keywords that LAMMPS prints as integers.
_INT_THERMO = ("Step", "Atoms", "Elapsed", "Elaplong", "Nbuild", "Ndanger")
# Dump custom attributes that are integers.
_INT_DUMP = ("id", "type", "mol")


class ReadError(ValueError):
    """Malformed or unusable input file; the message names file, line and problem."""

    def __init__(self, path, line: int | None, message: str):
        super().__init__(path, line, message)
        self.path, self.line, self.message = str(path), line, message

    def __str__(self) -> str:
        where = self.path if self.line is None else f"{self.path}, line {self.line}"
        return f"{where}: {self.message}"


class TruncatedWarning(UserWarning):
    """The file ends inside a thermo block or dump frame; the complete part was returned."""


def require_columns(df: pd.DataFrame, names: Iterable[str], source, line: int | None = None) -> None:
    """Raise :class:`ReadError` (naming ``source``) if any of ``names`` is not a column of ``df``."""
    missing = [n for n in names if n not in df.columns]
    if missing:
        raise ReadError(source, line, f"missing column(s) {', '.join(missing)}; "
                                      f"available: {', '.join(map(str, df.columns))}")


def _with_units(df: pd.DataFrame) -> pd.DataFrame:
    df.attrs["units"] = {c: UNITS[c] for c in df.columns if c in UNITS}
    return df


def _check_file(path) -> str:
    """Return ``path`` as str; raise FileNotFoundError / ReadError for a missing or empty file."""
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no such file: {path}")
    if os.path.getsize(path) == 0:
        raise ReadError(path, 1, "file is empty")
    return path


# --------------------------------------------------------------------------- log


def read_log(path) -> list[pd.DataFrame]:
    """Read the thermo blocks of a LIGGGHTS/LAMMPS log file, one DataFrame per ``run``.

    A block starts at a line whose first word is ``Step`` (the column names) and ends at
    ``Loop time of ...``. Lines inside a block that are not numeric rows of the header's
    width (WARNING, INFO, ...) are skipped. If the file ends inside a block, that block is
    returned with its complete rows and a :class:`TruncatedWarning` is emitted.
    """
    path = _check_file(path)
    blocks: list[tuple[list[str], list[list[float]]]] = []
    cur = None  # (columns, rows) of the open block
    cur_start = 0
    lineno, line, last_row_line = 0, "", 0
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            tokens = line.split()
            if not tokens:
                continue
            if tokens[0] == "Step":
                if cur is not None:
                    warnings.warn(f"{path}: thermo block starting at line {cur_start} has no "
                                  f"'Loop time' line before the next header at line {lineno}",
                                  TruncatedWarning, stacklevel=2)
                    blocks.append(cur)
                cur, cur_start = (tokens, []), lineno
            elif cur is not None and line.startswith("Loop time of"):
                blocks.append(cur)
                cur = None
            elif cur is not None and len(tokens) == len(cur[0]):
                try:
                    cur[1].append([float(t) for t in tokens])
                    last_row_line = lineno
                except ValueError:
                    pass
    if cur is not None:
        if last_row_line == lineno and not line.endswith("\n"):
            cur[1].pop()  # the final line was cut: its last number may be partial
        blocks.append(cur)
        warnings.warn(f"{path}: last thermo block (run {len(blocks) - 1}, header at line "
                      f"{cur_start}) is incomplete: no 'Loop time' line; returning its "
                      f"{len(cur[1])} complete row(s)", TruncatedWarning, stacklevel=2)
    if not blocks:
        raise ReadError(path, None, f"no thermo block (no line starting with 'Step') "
                                    f"in {lineno} line(s)")
    return [_thermo_frame(cols, rows) for cols, rows in blocks]


def _thermo_frame(columns: list[str], rows: list[list[float]]) -> pd.DataFrame:
    data = np.array(rows, dtype=float).reshape(len(rows), len(columns))
    df = pd.DataFrame(data, columns=columns)
    for c in _INT_THERMO:
        if c in df.columns and np.all(np.mod(df[c].to_numpy(), 1) == 0):
            df[c] = df[c].astype(np.int64)
    return _with_units(df)


def read_thermo(path) -> pd.DataFrame:
    """All thermo blocks of a log file in one DataFrame, with an int column ``run`` (0-based).

    Rows are all kept (LAMMPS repeats the boundary step as last row of run k and first row
    of run k+1; ``run`` tells them apart). Columns missing in a block are NaN.
    """
    blocks = read_log(path)
    parts = [b.assign(run=i) for i, b in enumerate(blocks)]
    parts = [p for p in parts if len(p)] or parts
    df = pd.concat(parts, ignore_index=True)
    df.insert(0, "run", df.pop("run").astype(np.int64))
    return _with_units(df)


# --------------------------------------------------------------------------- dumps


class _Truncated(Exception):
    """Internal: end of file reached inside a frame."""


class _Lines:
    """Lines of a text file with 1-based numbering and one line of lookahead."""

    def __init__(self, f):
        self._f = f
        self._next = f.readline()
        self.lineno = 0
        self.nchars = 0

    def get(self) -> str:
        """Next line; raise _Truncated at end of file."""
        line = self._next
        if not line:
            raise _Truncated
        self._next = self._f.readline()
        self.lineno += 1
        self.nchars += len(line)
        return line

    def at_eof(self) -> bool:
        return not self._next

    def skip_blank(self) -> bool:
        """Skip blank lines; return False at end of file."""
        while self._next and not self._next.strip():
            self.get()
        return bool(self._next)


def _progress_bar(path: str, enabled: bool):
    """A tqdm bar over the file's size, or None (disabled or tqdm not installed)."""
    if not enabled:
        return None
    try:
        from tqdm import tqdm
    except ImportError:
        return None
    return tqdm(total=os.path.getsize(path), unit="B", unit_scale=True,
                desc=os.path.basename(path))


def _item(src: _Lines, path: str, item: str) -> list[str]:
    """Read the line ``ITEM: <item> ...`` and return the words after ``<item>``."""
    text = src.get().strip()
    prefix = "ITEM: " + item
    if not text.startswith(prefix):
        raise ReadError(path, src.lineno, f"expected '{prefix}', found {text[:60]!r}")
    return text[len(prefix):].split()


def _int_line(src: _Lines, path: str, what: str) -> int:
    text = src.get().strip()
    try:
        value = int(text)
    except ValueError:
        raise ReadError(path, src.lineno, f"{what}: expected an integer, found {text[:60]!r}") from None
    if value < 0:
        raise ReadError(path, src.lineno, f"{what}: negative value {value}")
    return value


def _box(src: _Lines, path: str, flags: list[str]) -> dict:
    """Parse the 3 lines after ``ITEM: BOX BOUNDS <flags>`` (2 numbers, or 3 if triclinic)."""
    triclinic = flags[:3] == ["xy", "xz", "yz"]
    box = {"boundary": tuple(flags[3:] if triclinic else flags), "triclinic": triclinic}
    for axis, tilt in zip("xyz", ("xy", "xz", "yz")):
        words = src.get().split()
        try:
            values = [float(w) for w in words]
        except ValueError:
            values = []
        if len(values) != (3 if triclinic else 2):
            raise ReadError(path, src.lineno, f"box bounds for {axis}: expected "
                                              f"{3 if triclinic else 2} numbers, found {words}")
        box[axis + "lo"], box[axis + "hi"] = values[0], values[1]
        box[tilt] = values[2] if triclinic else 0.0
    return box


def _rows(src: _Lines, path: str, n: int, ncol: int, parse: bool, got: list[int]) -> np.ndarray | None:
    """Read ``n`` data rows of ``ncol`` values; ``got[0]`` counts rows read (for truncation)."""
    first = src.lineno + 1
    tokens: list[str] = []
    for i in range(n):
        words = src.get().split()
        if len(words) != ncol:
            if src.at_eof():  # last line of the file, cut short
                raise _Truncated
            raise ReadError(path, src.lineno, f"expected {ncol} values, found {len(words)}")
        got[0] = i + 1
        if parse:
            tokens.extend(words)
    if not parse:
        return None
    try:
        return np.array(tokens, dtype=float).reshape(n, ncol)
    except ValueError:
        for k in range(n * ncol):  # find the offending value for the message
            try:
                float(tokens[k])
            except ValueError:
                raise ReadError(path, first + k // ncol, f"non-numeric value {tokens[k]!r} "
                                                         f"in column {k % ncol + 1}") from None
        raise


def _frames(path: str, count_item: str, data_item: str, every: int, progress: bool,
            columns: list[str] | None, int_columns: list[str],
            default_ints: Iterable[str] = ()) -> Iterator[tuple[int, dict, pd.DataFrame]]:
    """Generator over the frames of a dump file (custom or local format).

    ``int_columns`` must exist and be integral; ``default_ints`` are converted where present.
    """
    bar = _progress_bar(path, progress)
    index = 0  # frames read completely
    try:
        with open(path) as f:
            src = _Lines(f)
            while src.skip_blank():
                start, timestep, n, got = src.lineno + 1, None, None, [0]
                try:
                    _item(src, path, "TIMESTEP")
                    timestep = _int_line(src, path, "TIMESTEP")
                    _item(src, path, count_item)
                    n = _int_line(src, path, count_item)
                    box = _box(src, path, _item(src, path, "BOX BOUNDS"))
                    names = _item(src, path, data_item)
                    header_line = src.lineno
                    if columns is not None:
                        if len(columns) != len(names):
                            raise ReadError(path, header_line, f"columns= gives {len(columns)} "
                                            f"name(s) but the file has {len(names)}: {names}")
                        names = list(columns)
                    data = _rows(src, path, n, len(names), index % every == 0, got)
                except _Truncated:
                    what = f"at timestep {timestep}" if timestep is not None else f"at line {start}"
                    rows = f"{got[0]} of {n} rows" if n is not None else "header incomplete"
                    warnings.warn(f"file {path}: last frame {what} truncated ({rows}); "
                                  f"stopping after {index} complete frame(s)",
                                  TruncatedWarning, stacklevel=2)
                    return
                if bar is not None:
                    bar.update(src.nchars - bar.n)
                index += 1
                if data is None:
                    continue
                df = pd.DataFrame(data, columns=names)
                require_columns(df, int_columns, path, header_line)
                for c in [c for c in default_ints if c in names and c not in int_columns] + int_columns:
                    values = df[c].to_numpy()
                    if not np.all(np.mod(values, 1) == 0):
                        raise ReadError(path, header_line, f"column {c!r} has non-integer values "
                                                           f"(timestep {timestep})")
                    df[c] = values.astype(np.int64)
                _with_units(df)
                df.attrs.update(timestep=timestep, box=box)
                yield timestep, box, df
            if index == 0:
                raise ReadError(path, max(src.lineno, 1), "file is empty (blank lines only)")
    finally:
        if bar is not None:
            bar.close()


def _check_every(every: int) -> int:
    if not isinstance(every, int) or every < 1:
        raise ValueError(f"every must be a positive integer, got {every!r}")
    return every


def read_dump(path, every: int = 1, progress: bool = False,
              int_columns: Iterable[str] = ()) -> Iterator[tuple[int, dict, pd.DataFrame]]:
    """Iterate over the frames of a ``dump custom`` text file: ``(timestep, box, atoms)``.

    The file is read incrementally, one frame at a time; ``every=k`` yields every k-th
    frame (frames in between are counted but not parsed). ``box`` is a dict with
    ``xlo, xhi, ylo, yhi, zlo, zhi`` (as written: the bounding box for triclinic),
    tilts ``xy, xz, yz`` (0.0 if orthogonal), ``triclinic`` and ``boundary`` flags.
    ``atoms`` has the columns of the ``ITEM: ATOMS`` line; ``id``, ``type``, ``mol`` and
    any ``int_columns`` are int64, the rest float. ``atoms.attrs`` holds ``units``,
    ``timestep`` and ``box``. ``progress=True`` shows a tqdm bar if tqdm is installed.
    A truncated last frame is dropped with a :class:`TruncatedWarning`.
    """
    path = _check_file(path)
    return _frames(path, "NUMBER OF ATOMS", "ATOMS", _check_every(every), progress,
                   None, list(int_columns), _INT_DUMP)


def read_dump_frames(path, every: int = 1, progress: bool = False,
                     int_columns: Iterable[str] = ()) -> dict[int, pd.DataFrame]:
    """All frames of a ``dump custom`` file as ``{timestep: atoms}`` (a repeated timestep keeps the later frame)."""
    return {t: df for t, _, df in read_dump(path, every, progress, int_columns)}


def read_dump_last(path, progress: bool = False,
                   int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame]:
    """The last complete frame of a ``dump custom`` file as ``(timestep, box, atoms)``."""
    return _last(path, read_dump(path, progress=progress, int_columns=int_columns))


def read_dump_local(path, every: int = 1, progress: bool = False, columns: list[str] | None = None,
                    int_columns: Iterable[str] = ()) -> Iterator[tuple[int, dict, pd.DataFrame]]:
    """Iterate over the frames of a ``dump local`` text file: ``(timestep, box, entries)``.

    Same as :func:`read_dump`, for ``ITEM: NUMBER OF ENTRIES`` / ``ITEM: ENTRIES``.
    ``columns`` renames the entry columns (same count, else :class:`ReadError`);
    ``int_columns`` (names after renaming) are converted to int64, e.g. contact ids
    written as ``1.000000e+00``; a non-integral value there raises :class:`ReadError`.
    """
    path = _check_file(path)
    return _frames(path, "NUMBER OF ENTRIES", "ENTRIES", _check_every(every), progress,
                   None if columns is None else list(columns), list(int_columns))


def read_dump_local_frames(path, every: int = 1, progress: bool = False,
                           columns: list[str] | None = None,
                           int_columns: Iterable[str] = ()) -> dict[int, pd.DataFrame]:
    """All frames of a ``dump local`` file as ``{timestep: entries}``."""
    return {t: df for t, _, df in read_dump_local(path, every, progress, columns, int_columns)}


def read_dump_local_last(path, progress: bool = False, columns: list[str] | None = None,
                         int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame]:
    """The last complete frame of a ``dump local`` file as ``(timestep, box, entries)``."""
    return _last(path, read_dump_local(path, progress=progress, columns=columns,
                                       int_columns=int_columns))


def _last(path, frames: Iterator) -> tuple[int, dict, pd.DataFrame]:
    last = None
    for last in frames:
        pass
    if last is None:
        raise ReadError(path, None, "no complete frame")
    return last
