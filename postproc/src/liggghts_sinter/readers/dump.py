"""``dump custom`` and ``dump local`` text files: frames as DataFrames, and a frame index.

A dump is a sequence of frames, each starting with an ``ITEM: TIMESTEP`` line. The frame
index (:func:`frame_index`) holds the byte offset, line number and timestep of every frame;
it is built once per file by one scan for ``ITEM: TIMESTEP`` (no parsing) and cached by
path, size and modification time, so a grown or rewritten file is indexed anew. Reading one
frame (:func:`read_dump_frame`, :func:`read_dump_step`, :func:`read_dump_last`, and the
``dump local`` twins) is then a seek to its offset, not a rescan of the file.
"""
from __future__ import annotations

import mmap
import os
import warnings
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd
from tqdm import tqdm

from .common import ReadError, TruncatedWarning, check_file, require_columns, steps_text, with_units

__all__ = [
    "FrameIndex", "frame_index",
    "read_dump", "read_dump_frames", "read_dump_frame", "read_dump_step", "read_dump_last",
    "read_dump_local", "read_dump_local_frames", "read_dump_local_frame", "read_dump_local_step",
    "read_dump_local_last", "DUMP_INT_COLUMNS",
]

#: dump custom attributes that are integers
DUMP_INT_COLUMNS = ("id", "type", "mol")
_CUSTOM = ("NUMBER OF ATOMS", "ATOMS")
_LOCAL = ("NUMBER OF ENTRIES", "ENTRIES")
_TIMESTEP = b"ITEM: TIMESTEP"


# --------------------------------------------------------------------------- frame index

@dataclass(frozen=True)
class FrameIndex:
    """Where the frames of a dump file start: ``offsets`` (bytes), ``lines`` (1-based line of
    the ``ITEM: TIMESTEP`` line) and ``steps`` (its timestep, -1 where the value is missing or
    not an integer: a frame cut short or malformed, found out when it is read)."""
    path: str
    size: int
    mtime_ns: int
    offsets: tuple[int, ...]
    lines: tuple[int, ...]
    steps: tuple[int, ...]

    def __len__(self) -> int:
        return len(self.offsets)


_INDEX_CACHE: dict[str, FrameIndex] = {}


def frame_index(path) -> FrameIndex:
    """The :class:`FrameIndex` of a dump file, from the cache if the file's size and
    modification time are unchanged, else by one scan of the file."""
    path = check_file(path)
    st = os.stat(path)
    key = os.path.realpath(path)
    cached = _INDEX_CACHE.get(key)
    if cached is not None and (cached.size, cached.mtime_ns) == (st.st_size, st.st_mtime_ns):
        return cached
    index = _build_index(path, st)
    _INDEX_CACHE[key] = index
    return index


def _build_index(path: str, st: os.stat_result) -> FrameIndex:
    offsets, lines, steps = [], [], []
    with open(path, "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as m:
        size = min(len(m), st.st_size)       # the file may grow while we scan: index what was there
        pos, line, counted = 0, 1, 0
        while True:
            hit = m.find(_TIMESTEP, pos, size)
            if hit < 0:
                break
            pos = hit + len(_TIMESTEP)
            if hit > 0 and m[hit - 1:hit] != b"\n":
                continue                     # not at the start of a line
            line += m[counted:hit].count(b"\n")
            counted = hit
            eol = m.find(b"\n", pos, size)
            value_end = m.find(b"\n", eol + 1, size) if eol >= 0 else -1
            try:
                step = int(m[eol + 1:value_end]) if value_end >= 0 else -1
            except ValueError:
                step = -1
            offsets.append(hit)
            lines.append(line)
            steps.append(step)
    return FrameIndex(path, st.st_size, st.st_mtime_ns, tuple(offsets), tuple(lines), tuple(steps))


# --------------------------------------------------------------------------- parsing


class _Truncated(Exception):
    """Internal: end of file reached inside a frame."""


class _Lines:
    """Lines of a binary file (decoded) with 1-based numbering and one line of lookahead."""

    def __init__(self, f, lineno: int = 0):
        self._f = f
        self._next = f.readline()
        self.lineno = lineno
        self.nbytes = 0

    def get(self) -> str:
        """Next line; raise _Truncated at end of file."""
        line = self._next
        if not line:
            raise _Truncated
        self._next = self._f.readline()
        self.lineno += 1
        self.nbytes += len(line)
        return line.decode("utf-8", "replace")

    def at_eof(self) -> bool:
        return not self._next

    def skip_blank(self) -> bool:
        """Skip blank lines; return False at end of file."""
        while self._next and not self._next.strip():
            self.get()
        return bool(self._next)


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


def _frames(path: str, items: tuple[str, str], every: int = 1, progress: bool = False,
            columns: list[str] | None = None, int_columns: Iterable[str] = (),
            default_ints: Iterable[str] = (), start: tuple[int, int] = (0, 0),
            max_frames: int | None = None) -> Iterator[tuple[int, dict, pd.DataFrame]]:
    """Generator over the frames of a dump file (``items``: _CUSTOM or _LOCAL).

    ``int_columns`` must exist and be integral; ``default_ints`` are converted where present.
    ``start``: (byte offset, lines before it) of the first frame to read (from the frame
    index); ``max_frames``: stop after that many complete frames."""
    count_item, data_item = items
    int_columns = list(int_columns)
    bar = tqdm(total=os.path.getsize(path), unit="B", unit_scale=True,
               desc=os.path.basename(path)) if progress else None
    index = 0  # frames read completely
    try:
        with open(path, "rb") as f:
            f.seek(start[0])
            src = _Lines(f, start[1])
            while (max_frames is None or index < max_frames) and src.skip_blank():
                first, timestep, n, got = src.lineno + 1, None, None, [0]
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
                    what = f"at timestep {timestep}" if timestep is not None else f"at line {first}"
                    rows = f"{got[0]} of {n} rows" if n is not None else "header incomplete"
                    warnings.warn(f"file {path}: last frame {what} truncated ({rows}); "
                                  f"stopping after {index} complete frame(s)",
                                  TruncatedWarning, stacklevel=3)
                    return
                if bar is not None:
                    bar.update(start[0] + src.nbytes - bar.n)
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
                with_units(df)
                df.attrs.update(timestep=timestep, box=box)
                yield timestep, box, df
            if index == 0 and start[0] == 0:
                raise ReadError(path, max(src.lineno, 1), "file is empty (blank lines only)")
    finally:
        if bar is not None:
            bar.close()


def _check_every(every: int) -> int:
    if not isinstance(every, int) or every < 1:
        raise ValueError(f"every must be a positive integer, got {every!r}")
    return every


def _frame_at(path, k: int, items, columns=None, int_columns=(), default_ints=()):
    """Frame number ``k`` (0-based; negative from the end) of the index as (timestep, box, df),
    or None if that frame is cut short (with a TruncatedWarning). IndexError if out of range."""
    index = frame_index(path)
    if not -len(index) <= k < len(index):
        raise IndexError(f"{path}: frame {k} out of range ({len(index)} frame(s))")
    k %= len(index)
    start = (index.offsets[k], index.lines[k] - 1)
    return next(_frames(index.path, items, columns=columns, int_columns=int_columns,
                        default_ints=default_ints, start=start, max_frames=1), None)


def _frame_of_step(path, step: int, items, **kw):
    """The (last) frame with timestep ``step``; ReadError naming the steps there are."""
    index = frame_index(path)
    where = [k for k, s in enumerate(index.steps) if s == step]
    found = _frame_at(path, where[-1], items, **kw) if where else None
    if found is None:
        raise ReadError(index.path, None, f"no complete frame at timestep {step}; timesteps: "
                                          f"{steps_text(s for s in index.steps if s >= 0)}")
    return found


def _last_frame(path, items, **kw):
    """The last complete frame: from the end of the index back past frames cut short."""
    index = frame_index(path)
    for k in range(len(index) - 1, -1, -1):
        found = _frame_at(path, k, items, **kw)
        if found is not None:
            return found
    raise ReadError(index.path, None, "no complete frame")


# --------------------------------------------------------------------------- dump custom

def read_dump(path, every: int = 1, progress: bool = False,
              int_columns: Iterable[str] = ()) -> Iterator[tuple[int, dict, pd.DataFrame]]:
    """Iterate over the frames of a ``dump custom`` text file: ``(timestep, box, atoms)``.

    The file is read incrementally, one frame at a time; ``every=k`` yields every k-th
    frame (frames in between are counted but not parsed). ``box`` is a dict with
    ``xlo, xhi, ylo, yhi, zlo, zhi`` (as written: the bounding box for triclinic),
    tilts ``xy, xz, yz`` (0.0 if orthogonal), ``triclinic`` and ``boundary`` flags.
    ``atoms`` has the columns of the ``ITEM: ATOMS`` line; ``id``, ``type``, ``mol`` and
    any ``int_columns`` are int64, the rest float. ``atoms.attrs`` holds ``units``,
    ``timestep`` and ``box``. ``progress=True`` shows a tqdm bar over the file's bytes.
    A truncated last frame is dropped with a :class:`TruncatedWarning`.
    """
    path = check_file(path)
    return _frames(path, _CUSTOM, _check_every(every), progress, None, int_columns, DUMP_INT_COLUMNS)


def read_dump_frames(path, every: int = 1, progress: bool = False,
                     int_columns: Iterable[str] = ()) -> dict[int, pd.DataFrame]:
    """All frames of a ``dump custom`` file as ``{timestep: atoms}`` (a repeated timestep keeps the later frame)."""
    return {t: df for t, _, df in read_dump(path, every, progress, int_columns)}


def read_dump_frame(path, k: int, int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame] | None:
    """Frame ``k`` (0-based, negative counts from the end) of a ``dump custom`` file, by a seek
    through :func:`frame_index`; None (and a :class:`TruncatedWarning`) if it is cut short."""
    return _frame_at(path, k, _CUSTOM, int_columns=int_columns, default_ints=DUMP_INT_COLUMNS)


def read_dump_step(path, step: int, int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame]:
    """The frame of timestep ``step`` (the later one if repeated) of a ``dump custom`` file;
    ReadError if there is no complete frame of that step."""
    return _frame_of_step(path, step, _CUSTOM, int_columns=int_columns, default_ints=DUMP_INT_COLUMNS)


def read_dump_last(path, int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame]:
    """The last complete frame of a ``dump custom`` file as ``(timestep, box, atoms)``
    (a frame cut short at the end is skipped with a :class:`TruncatedWarning`)."""
    return _last_frame(path, _CUSTOM, int_columns=int_columns, default_ints=DUMP_INT_COLUMNS)


# --------------------------------------------------------------------------- dump local

def read_dump_local(path, every: int = 1, progress: bool = False, columns: list[str] | None = None,
                    int_columns: Iterable[str] = ()) -> Iterator[tuple[int, dict, pd.DataFrame]]:
    """Iterate over the frames of a ``dump local`` text file: ``(timestep, box, entries)``.

    Same as :func:`read_dump`, for ``ITEM: NUMBER OF ENTRIES`` / ``ITEM: ENTRIES``.
    ``columns`` renames the entry columns (same count, else :class:`ReadError`);
    ``int_columns`` (names after renaming) are converted to int64, e.g. contact ids
    written as ``1.000000e+00``; a non-integral value there raises :class:`ReadError`.
    """
    path = check_file(path)
    return _frames(path, _LOCAL, _check_every(every), progress,
                   None if columns is None else list(columns), int_columns)


def read_dump_local_frames(path, every: int = 1, progress: bool = False,
                           columns: list[str] | None = None,
                           int_columns: Iterable[str] = ()) -> dict[int, pd.DataFrame]:
    """All frames of a ``dump local`` file as ``{timestep: entries}``."""
    return {t: df for t, _, df in read_dump_local(path, every, progress, columns, int_columns)}


def read_dump_local_frame(path, k: int, columns: list[str] | None = None,
                          int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame] | None:
    """Frame ``k`` of a ``dump local`` file (see :func:`read_dump_frame`)."""
    return _frame_at(path, k, _LOCAL, columns=columns, int_columns=int_columns)


def read_dump_local_step(path, step: int, columns: list[str] | None = None,
                         int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame]:
    """The frame of timestep ``step`` of a ``dump local`` file (see :func:`read_dump_step`)."""
    return _frame_of_step(path, step, _LOCAL, columns=columns, int_columns=int_columns)


def read_dump_local_last(path, columns: list[str] | None = None,
                         int_columns: Iterable[str] = ()) -> tuple[int, dict, pd.DataFrame]:
    """The last complete frame of a ``dump local`` file as ``(timestep, box, entries)``."""
    return _last_frame(path, _LOCAL, columns=columns, int_columns=int_columns)
