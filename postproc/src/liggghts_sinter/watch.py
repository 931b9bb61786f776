"""Live progress of a running hot-press cycle: follow its growing ``log.lammps`` and show one line.

The line (:func:`status_line`) has the stage, T [°C], rho_rel, the fraction of the cycle done
(thermo column ``progress``: program time / cycle time), the elapsed wall time, an ETA and the
CPU time LAMMPS expects the current stage to need still (``cpuremain``, column ``cpu_left``).
ETA = the steps the rest of the cycle needs (column ``stepleft``, in.cycle's estimate from the
schedule and the adaptive scale, A70) x the wall time per step over the last
:data:`RATE_WINDOW_S` seconds x the growth of the cost per step still to come: a step costs about
in proportion to the contacts (columns n_IJ), and until the end of the hold the contacts are
expected to reach :data:`CONTACT_GROWTH` x those after the loading (A79). From a log without
``stepleft``, (1 - progress) / the rate of progress.

On a terminal the line is rewritten in place (``\\r``); otherwise (CI, a file) a plain line is
printed every ``interval`` seconds. The watch ends when the run ends: with ``pid`` when that
process is gone, without it when the cycle is done (progress 1 and its run block closed, or a
``Total wall time`` line); at an ``ERROR`` line in any case. The last line is then printed once
more. Thermo column names come from :mod:`liggghts_sinter.cycle`.
"""
from __future__ import annotations

import os
import shutil
import sys
import time
from collections import deque
from datetime import datetime
from pathlib import Path

from .cycle import SINTERING_STAGES, STAGE_NAMES, STEPS_LEFT, contact_count_columns, short_thermo_name

__all__ = ["LogFollower", "ThermoState", "ProgressRate", "status_line", "watch", "RATE_WINDOW_S", "CONTACT_GROWTH"]

RATE_WINDOW_S = 120.0      # wall time over which the rate of progress is measured
RATE_MIN_SPAN_S = 5.0      # no ETA from rows that arrived closer together than this
CONTACT_GROWTH = 2.0       # contacts at the end of the hold / after the loading (Sec. 3.4: "around two times")
BAR_WIDTH = 20


class LogFollower:
    """The complete lines appended to a (growing) text file since the last call."""

    def __init__(self, path):
        self.path = Path(path)
        self._f = None
        self._partial = b""

    def new_lines(self) -> list[str]:
        if self._f is None:
            try:
                self._f = open(self.path, "rb")
            except FileNotFoundError:
                return []
        data = self._partial + self._f.read()
        *lines, self._partial = data.split(b"\n")      # the last piece has no newline yet
        return [line.decode("utf-8", "replace") for line in lines]

    def close(self) -> None:
        if self._f is not None:
            self._f.close()


class ThermoState:
    """What the log has said so far: the latest value of every thermo column (short names, merged
    over blocks), the start of the first run, the end of the run and any ERROR line."""

    def __init__(self):
        self.values: dict[str, float] = {}
        self.rows = 0
        self.started: datetime | None = None
        self.finished_at: datetime | None = None      # "finish time" of the last closed run block
        self.total_wall_s: float | None = None
        self.error: str | None = None
        self.finished_line = False                    # in.cycle's own last line, "cycle finished: ..."
        self.looks_like_log = False                   # a LIGGGHTS/LAMMPS banner or a thermo header seen
        self._columns: list[str] | None = None

    @property
    def cycle_done(self) -> bool:
        """The cycle's program is complete: in.cycle's "cycle finished" line, progress 1 and its run
        block closed, or the log's end."""
        return self.finished_line or self.total_wall_s is not None or \
            (self._columns is None and self.values.get("progress", 0) >= 1 - 1e-9)

    def elapsed(self, now: datetime) -> float | None:
        """Wall seconds since the first run started: to ``now``, or to the log's end once the cycle is done."""
        if self.total_wall_s is not None:
            return self.total_wall_s
        if self.started is None:
            return None
        end = self.finished_at if self.cycle_done and self.finished_at is not None else now
        return (end - self.started).total_seconds()

    @staticmethod
    def _date(words: list[str]) -> datetime | None:
        try:                                      # LAMMPS prints ctime(): "Wed Dec 16 10:01:12 2026"
            return datetime.strptime(" ".join(words), "%a %b %d %H:%M:%S %Y")
        except ValueError:
            return None

    def feed(self, line: str) -> bool:
        """Take one log line; True if it was a thermo row."""
        words = line.split()
        if not words:
            return False
        if words[0] in ("LIGGGHTS", "LAMMPS") and len(words) > 1 and words[1].startswith("("):
            self.looks_like_log = True
        if words[0] == "Step":
            self._columns = [short_thermo_name(w) for w in words]
            self.looks_like_log = True
        elif line.startswith("Loop time of"):
            self._columns = None
            if "finish time" in line:             # LIGGGHTS: "..., finish time Wed Dec 16 10:01:26 2026"
                self.finished_at = self._date(line.split("finish time", 1)[1].split()) or self.finished_at
        elif line.startswith("Setting up run at") and self.started is None:
            self.started = self._date(words[4:9])
        elif line.startswith("Total wall time:"):
            h, m, s = (int(x) for x in words[3].split(":"))
            self.total_wall_s = 3600.0 * h + 60.0 * m + s
        elif words[0].startswith("ERROR"):
            self.error = line.strip()
        elif line.startswith("cycle finished"):
            self.finished_line = True
        elif self._columns is not None and len(words) == len(self._columns):
            try:
                row = [float(w) for w in words]
            except ValueError:
                return False
            self.values.update(zip(self._columns, row))
            self.rows += 1
            return True
        return False


class ProgressRate:
    """The wall time per step (and per progress) over the last ``window`` seconds, and the ETA from it."""

    def __init__(self, window: float = RATE_WINDOW_S, min_span: float = RATE_MIN_SPAN_S):
        self.window, self.min_span = window, min_span
        self._samples: deque[tuple[float, float, float | None, float | None]] = deque()
        self._steps_left: float | None = None
        self._stage: float | None = None
        self._contacts_loaded: float | None = None      # contacts at the first row after the loading

    def add(self, t: float, progress: float, step: float | None = None, steps_left: float | None = None,
            contacts: float | None = None, stage: float | None = None) -> None:
        if self._samples and self._samples[-1][0] == t:       # rows read in one look: keep the last
            self._samples.pop()
        self._samples.append((t, progress, step, contacts))
        self._steps_left, self._stage = steps_left, stage
        if self._contacts_loaded is None and stage is not None and stage > 1 and contacts is not None:
            self._contacts_loaded = contacts
        while len(self._samples) > 2 and t - self._samples[1][0] >= self.window:
            self._samples.popleft()

    def _cost_growth(self) -> float:
        """Cost per step still to come / over the window: the contacts expected by the end of the hold
        (CONTACT_GROWTH x those after the loading; in the loading x those so far) over the window's mean."""
        s = list(self._samples)
        steps = [b[2] - a[2] for a, b in zip(s, s[1:])]
        if any(x[3] is None for x in s) or sum(steps) <= 0:
            return 1.0
        mean = sum(d * (a[3] + b[3]) / 2 for d, a, b in zip(steps, s, s[1:])) / sum(steps)
        now = s[-1][3]
        if mean <= 0 or (self._stage is not None and self._stage > max(SINTERING_STAGES)):
            return 1.0 if mean <= 0 else max(now, mean) / mean
        expected = CONTACT_GROWTH * (self._contacts_loaded if self._contacts_loaded is not None else now)
        return max(now, expected, mean) / mean

    def eta(self) -> float | None:
        """Seconds to the cycle's end at the cost per step to come (or rate of progress); None
        until it is measurable."""
        if len(self._samples) < 2:
            return None
        (t0, p0, s0, _), (t1, p1, s1, _) = self._samples[0], self._samples[-1]
        if t1 - t0 < self.min_span:
            return None
        if self._steps_left is not None and s0 is not None and s1 is not None:
            return max(0.0, self._steps_left) * (t1 - t0) / (s1 - s0) * self._cost_growth() if s1 > s0 else None
        if p1 <= p0:
            return None
        return max(0.0, (1.0 - p1) * (t1 - t0) / (p1 - p0))


def _hms(seconds: float | None) -> str:
    if seconds is None or seconds != seconds:
        return "--:--:--"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


def status_line(values: dict, elapsed_s: float | None, eta_s: float | None, bar: bool = True) -> str:
    """One line: stage, T, rho_rel, progress (with a text bar), elapsed, ETA, stage CPU left."""
    if "stage" in values:
        stage = int(round(values["stage"]))
        parts = [f"stage {stage} {STAGE_NAMES.get(stage, '?')}"]
    else:
        parts = ["stage -"]
    parts.append(f"T {values['T_C']:.0f} °C" if "T_C" in values else "T -")
    parts.append(f"ρ_rel {values['rho_rel']:.4f}" if "rho_rel" in values else "ρ_rel -")
    if "progress" in values:
        p = min(max(values["progress"], 0.0), 1.0)
        done = int(round(p * BAR_WIDTH))
        parts.append((f"[{'#' * done}{'-' * (BAR_WIDTH - done)}] " if bar else "") + f"{100 * p:5.1f} %")
    parts.append(f"elapsed {_hms(elapsed_s)}")
    parts.append(f"ETA {_hms(eta_s)}")
    if "cpu_left" in values:
        parts.append(f"stage CPU left {_hms(values['cpu_left'])}")
    return " | ".join(parts)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:                                    # a zombie (exited, not yet reaped) has ended too
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except (OSError, IndexError):
        return True


def watch(log, pid: int | None = None, interval: float | None = None, poll: float = 1.0,
          wait_s: float = 60.0, out=None, clock=time.time) -> int:
    """Follow ``log`` until the run ends (see the module docstring); returns 0 if the cycle was
    done, 1 at an ERROR line or if the process ended before the cycle was done, 2 if the log
    never had a thermo row (without ``pid``: missing, or not grown, for ``wait_s``; with it: before
    the process ended), is not a LIGGGHTS log (no banner nor thermo header within ``wait_s``), or
    is a folder.
    ``interval``: seconds between lines when ``out`` is not a terminal (default 30; on a
    terminal the line is rewritten every ``poll`` seconds)."""
    out = out or sys.stdout
    tty = out.isatty()
    interval = poll if tty else (30.0 if interval is None else interval)
    follower, state, rate = LogFollower(log), ThermoState(), ProgressRate()
    if follower.path.is_dir():
        print(f"ERROR: {follower.path} is a folder: give its log.lammps", file=sys.stderr)
        return 2
    t_start = clock()
    last_growth = t_start        # when the log last grew: a log that stopped before a thermo row is given up
    last_print = None
    try:
        while True:
            gone = pid is not None and not _alive(pid)     # before reading: catch its last lines
            now = clock()
            lines = follower.new_lines()
            if lines:
                last_growth = now
            for line in lines:
                if state.feed(line) and "progress" in state.values:
                    counts = contact_count_columns(state.values)
                    rate.add(now, state.values["progress"], state.values.get("step"), state.values.get(STEPS_LEFT),
                             sum(state.values[c] for c in counts) if counts else None, state.values.get("stage"))
            ended = state.error is not None or gone or (pid is None and state.cycle_done)
            if state.rows == 0 and not ended:
                if now - t_start > wait_s:
                    if pid is None and not follower.path.exists():
                        print(f"ERROR: no log {follower.path} after {wait_s:g} s", file=sys.stderr)
                        return 2
                    if follower.path.exists() and not state.looks_like_log:
                        print(f"ERROR: {follower.path} is not a LIGGGHTS log: no LIGGGHTS/LAMMPS banner nor thermo "
                              f"header in it after {wait_s:g} s", file=sys.stderr)
                        return 2
                    if pid is None and now - last_growth > wait_s:   # no process to follow: a dead log
                        print(f"ERROR: {follower.path} has no thermo row and has not grown for {wait_s:g} s (a run "
                              "that stopped before its first thermo row?)", file=sys.stderr)
                        return 2
                time.sleep(poll)
                continue
            elapsed = state.elapsed(datetime.now())
            if elapsed is None:
                elapsed = now - t_start
            if ended or last_print is None or now - last_print >= interval:
                line = status_line(state.values, elapsed, 0.0 if state.cycle_done else rate.eta())
                if tty:
                    width = shutil.get_terminal_size().columns
                    out.write("\r" + line[:max(width - 1, 20)] + "\x1b[K" + ("\n" if ended else ""))
                else:
                    out.write(line + "\n")
                out.flush()
                last_print = now
            if ended:
                break
            time.sleep(poll)
    finally:
        follower.close()
    if state.error is not None:
        print(f"ERROR: the run stopped: {state.error}", file=sys.stderr)
        return 1
    if state.rows == 0:
        print(f"ERROR: the process ended before {follower.path} had a thermo row", file=sys.stderr)
        return 2
    if not state.cycle_done:
        print(f"ERROR: the process ended before the cycle was done (progress "
              f"{100 * state.values.get('progress', 0):.1f} % in {follower.path})", file=sys.stderr)
        return 1
    return 0
