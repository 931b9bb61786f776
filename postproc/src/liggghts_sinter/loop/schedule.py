"""A process schedule: furnace temperature [°C] and punch pressure [MPa] as piecewise-linear
functions of process time [s] (0 MPa = pressureless).

Built from breakpoints (:class:`Schedule` ``(times_s, temperature_C, pressure_MPa)``, the
pressure either one value per breakpoint or a separate ``pressure_points`` list of (t_s, p_MPa)),
by :meth:`Schedule.constant_rate`, from a list of segments (:meth:`Schedule.from_segments`: ramps,
holds, pressure steps) or from a measured furnace record (:meth:`Schedule.from_record`). After the
last breakpoint every value stays at its last one.
:meth:`Schedule.write_liggghts_programs` writes the ``file`` programs of fix sinter/temperature and
fix sinter/press (``units process``: ``time_min T_C`` / ``time_min p_MPa`` lines, A31).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Schedule", "Segment", "SEGMENT_KEYS", "PRESSURE_STEP_S", "RECORD_TOLERANCE_K", "follow_record",
           "record_tolerance"]

KELVIN = 273.15
#: a pressure step at a segment's start is a linear ramp over this time [s] (the programs are
#: piecewise linear in time; a press needs seconds to change its load) (A75)
PRESSURE_STEP_S = 10.0
#: a measured furnace record becomes a program within this temperature [K] (A75)
RECORD_TOLERANCE_K = 0.5
#: segment keys -> meaning (one of to_C with rate_K_per_min, or hold_min; pressure_MPa optional)
SEGMENT_KEYS = {"to_C": "ramp to this temperature [degC]", "rate_K_per_min": "|heating or cooling rate| of the ramp [K/min]",
                "hold_min": "hold at the present temperature [min]",
                "pressure_MPa": "punch pressure during the segment [MPa] (a change is a step at its start)"}


@dataclass(frozen=True)
class Segment:
    """One linear piece [t0_s, t1_s) of a program: value v0 -> v1."""
    quantity: str      # "temperature_C" or "pressure_MPa"
    t0_s: float
    t1_s: float
    v0: float
    v1: float


def _points(name: str, t, v, lowest: float, strict: bool) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray(t, dtype=float).ravel()
    v = np.asarray(v, dtype=float).ravel()
    if t.size < 2:
        raise ValueError(f"{name} program: needs at least two breakpoints, got {t.size}")
    if t.size != v.size:
        raise ValueError(f"{name} program: {t.size} times but {v.size} values")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise ValueError(f"{name} program: times and values must be finite numbers")
    if t[0] != 0.0:
        raise ValueError(f"{name} program: the first breakpoint must be at time 0 s, got {t[0]:g} s")
    if np.any(np.diff(t) <= 0):
        k = int(np.argmax(np.diff(t) <= 0))
        raise ValueError(f"{name} program: time must increase strictly (breakpoint {k + 2}: {t[k + 1]:g} s after {t[k]:g} s)")
    bad = v <= lowest if strict else v < lowest
    if np.any(bad):
        k = int(np.argmax(bad))
        raise ValueError(f"{name} program: value {v[k]:g} at {t[k]:g} s must be {'>' if strict else '>='} {lowest:g}")
    return t, v


class Schedule:
    """Furnace temperature [°C] and punch pressure [MPa] against process time [s]."""

    record_tolerance_K = None       # a program from a measured record: the tolerance it follows it within [K]

    def __init__(self, times_s, temperature_C, pressure_MPa=0.0, pressure_points=None):
        self._tT, self._T = _points("temperature", times_s, temperature_C, -KELVIN, strict=True)
        if pressure_points is not None:
            pts = np.asarray(pressure_points, dtype=float)
            if pts.ndim != 2 or pts.shape[1] != 2:
                raise ValueError("pressure_points: expected a list of (time_s, pressure_MPa) pairs")
            self._tp, self._p = _points("pressure", pts[:, 0], pts[:, 1], 0.0, strict=False)
        else:
            p = np.broadcast_to(np.asarray(pressure_MPa, dtype=float), self._tT.shape) \
                if np.ndim(pressure_MPa) == 0 else pressure_MPa
            self._tp, self._p = _points("pressure", self._tT, p, 0.0, strict=False)

    @classmethod
    def constant_rate(cls, T_start_C: float, T_end_C: float, rate_K_per_min: float, hold_min: float = 0.0,
                      pressure_MPa: float = 0.0) -> "Schedule":
        """Ramp T_start -> T_end at the rate (heating or cooling), then hold, at constant pressure."""
        for name, x in (("T_start_C", T_start_C), ("T_end_C", T_end_C), ("rate_K_per_min", rate_K_per_min),
                        ("hold_min", hold_min), ("pressure_MPa", pressure_MPa)):
            if not np.isfinite(x):
                raise ValueError(f"Schedule.constant_rate: {name} must be a finite number, got {x!r}")
        if not rate_K_per_min > 0:
            raise ValueError(f"Schedule.constant_rate: rate_K_per_min must be > 0, got {rate_K_per_min:g}")
        if T_end_C == T_start_C:
            raise ValueError("Schedule.constant_rate: T_end_C equals T_start_C (no ramp; give a hold schedule)")
        if hold_min < 0:
            raise ValueError(f"Schedule.constant_rate: hold_min must be >= 0, got {hold_min:g}")
        t_ramp = abs(T_end_C - T_start_C) / rate_K_per_min * 60.0
        t = [0.0, t_ramp] + ([t_ramp + hold_min * 60.0] if hold_min > 0 else [])
        T = [T_start_C, T_end_C] + ([T_end_C] if hold_min > 0 else [])
        return cls(t, T, pressure_MPa)

    @classmethod
    def from_segments(cls, T_start_C: float, segments, pressure_MPa: float = 0.0) -> "Schedule":
        """A program of segments from ``T_start_C`` at ``pressure_MPa``: each segment a dict, a ramp
        ``{"to_C": T, "rate_K_per_min": r}`` (heating or cooling) or a hold ``{"hold_min": m}``, each
        optionally with ``pressure_MPa`` (held during the segment; a change is a step at its start,
        ramped over PRESSURE_STEP_S). ValueError names the segment."""
        if not isinstance(segments, (list, tuple)) or not segments:
            raise ValueError("segments: needs a list of at least one segment")
        if not np.isfinite(T_start_C):
            raise ValueError(f"T_start_C must be a finite number, got {T_start_C!r}")
        t, T = [0.0], [float(T_start_C)]
        tp, pp = [0.0], [float(pressure_MPa)]
        for n, seg in enumerate(segments, 1):
            where = f"segment {n}"
            if not isinstance(seg, dict):
                raise ValueError(f"{where}: expected a table such as {{to_C = 1400, rate_K_per_min = 10}} or {{hold_min = 30}}")
            unknown = sorted(set(seg) - set(SEGMENT_KEYS))
            if unknown:
                raise ValueError(f"{where}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(SEGMENT_KEYS)}")
            for k, v in seg.items():
                if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
                    raise ValueError(f"{where}: {k} = {v!r} is not a finite number")
            ramp, hold = "to_C" in seg, "hold_min" in seg
            if ramp == hold or ramp != ("rate_K_per_min" in seg):
                raise ValueError(f"{where}: give either to_C with rate_K_per_min (a ramp) or hold_min (a hold)")
            p = float(seg.get("pressure_MPa", pp[-1]))
            if p < 0:
                raise ValueError(f"{where}: pressure_MPa = {p:g} must be >= 0")
            if ramp:
                if not seg["rate_K_per_min"] > 0:
                    raise ValueError(f"{where}: rate_K_per_min = {seg['rate_K_per_min']:g} must be > 0")
                if seg["to_C"] == T[-1]:
                    raise ValueError(f"{where}: to_C = {seg['to_C']:g} is the temperature already reached (a hold: hold_min)")
                dt = abs(seg["to_C"] - T[-1]) / seg["rate_K_per_min"] * 60.0
                T_next = float(seg["to_C"])
            else:
                if not seg["hold_min"] > 0:
                    raise ValueError(f"{where}: hold_min = {seg['hold_min']:g} must be > 0")
                dt, T_next = seg["hold_min"] * 60.0, T[-1]
            if p != pp[-1]:                 # the step: over PRESSURE_STEP_S, or the segment if shorter
                ramp_s = min(PRESSURE_STEP_S, 0.5 * dt)
                if t[-1] > tp[-1]:
                    tp.append(t[-1])
                    pp.append(pp[-1])
                tp.append(t[-1] + ramp_s)
                pp.append(p)
            t.append(t[-1] + dt)
            T.append(T_next)
        if tp[-1] < t[-1]:
            tp.append(t[-1])
            pp.append(pp[-1])
        return cls(t, T, pressure_points=list(zip(tp, pp)))

    @classmethod
    def from_record(cls, time_s, temperature_C, pressure_MPa=None, tolerance_K: float | None = None) -> "Schedule":
        """The program of a measured furnace record (times from its first row): the temperature
        followed within ``tolerance_K`` (default :func:`record_tolerance`; :func:`follow_record`:
        reversals smaller than it are noise, not a cooling), and the pressure column, if any, within
        1 % of its largest value. The tolerance used is ``schedule.record_tolerance_K``."""
        t = np.asarray(time_s, float).ravel()
        T = np.asarray(temperature_C, float).ravel()
        if t.size < 2 or t.size != T.size:
            raise ValueError(f"a measured program needs at least two rows of time and temperature (got {t.size})")
        tol = record_tolerance(T) if tolerance_K is None else float(tolerance_K)
        if not tol > 0:
            raise ValueError(f"the record's tolerance must be > 0 K, got {tolerance_K!r}")
        t = t - t[0]
        kt, vT = follow_record(t, T, tol)
        if pressure_MPa is None:
            out = cls(kt, vT, 0.0)
        else:
            p = np.asarray(pressure_MPa, float).ravel()
            kp, vp = follow_record(t, p, max(0.01 * float(np.max(p)), 1e-6), monotone_pieces=False)
            out = cls(kt, vT, pressure_points=list(zip(kp, np.maximum(vp, 0.0))))
        out.record_tolerance_K = tol
        return out

    @property
    def end_s(self) -> float:
        """Process time of the last breakpoint of either program [s]."""
        return float(max(self._tT[-1], self._tp[-1]))

    @property
    def segments(self) -> list[Segment]:
        """The linear pieces of both programs, temperature first."""
        out = [Segment("temperature_C", *map(float, (self._tT[k], self._tT[k + 1], self._T[k], self._T[k + 1])))
               for k in range(self._tT.size - 1)]
        out += [Segment("pressure_MPa", *map(float, (self._tp[k], self._tp[k + 1], self._p[k], self._p[k + 1])))
                for k in range(self._tp.size - 1)]
        return out

    @property
    def temperature_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints (t_s, T_C) of the furnace program."""
        return self._tT.copy(), self._T.copy()

    @property
    def pressure_points(self) -> tuple[np.ndarray, np.ndarray]:
        """Breakpoints (t_s, p_MPa) of the punch program."""
        return self._tp.copy(), self._p.copy()

    @property
    def pressureless(self) -> bool:
        return bool(np.all(self._p == 0.0))

    def temperature_C(self, t_s):
        """Furnace temperature [°C] at process time(s) t_s."""
        return np.interp(t_s, self._tT, self._T)

    def pressure_MPa(self, t_s):
        """Punch pressure [MPa] at process time(s) t_s."""
        return np.interp(t_s, self._tp, self._p)

    def write_liggghts_programs(self, folder) -> dict:
        """Write ``temperature.program`` and ``pressure.program`` into ``folder`` (process units,
        the ``file`` option of fix sinter/temperature / fix sinter/press); returns their paths."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        # the press program must not end before the temperature program: the press fix follows its clock
        tp, p = self._tp, self._p
        if tp[-1] < self._tT[-1]:
            tp, p = np.append(tp, self._tT[-1]), np.append(p, p[-1])
        paths = {"temperature": folder / "temperature.program", "pressure": folder / "pressure.program"}
        for key, (t, v, head) in {"temperature": (self._tT, self._T, "time_min T_C"),
                                  "pressure": (tp, p, "time_min p_MPa")}.items():
            lines = [f"# {head}: liggghts_sinter.loop.schedule.Schedule (process units, A31)"]
            lines += [f"{ti / 60.0:.17g} {vi:.17g}" for ti, vi in zip(t, v)]
            paths[key].write_text("\n".join(lines) + "\n")
        return paths

    def __repr__(self) -> str:
        return (f"Schedule({self._tT.size} temperature breakpoints {self._T[0]:g}->{self._T[-1]:g} degC, "
                f"{self._tp.size} pressure breakpoints, end {self.end_s:g} s)")


def record_tolerance(x) -> float:
    """The tolerance of a measured temperature record [K]: RECORD_TOLERANCE_K, or ten times the
    record's noise where that is larger (the noise from the rows' second differences, robust
    (median absolute deviation), which a smooth program does not have) (A75)."""
    x = np.asarray(x, float)
    if x.size < 5:
        return RECORD_TOLERANCE_K
    d2 = np.diff(x, 2)
    noise = float(np.median(np.abs(d2 - np.median(d2)))) / 0.6745 / np.sqrt(6.0)
    return max(RECORD_TOLERANCE_K, 10.0 * noise)


def follow_record(t, x, tolerance: float, monotone_pieces: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints of a piecewise-linear program within ``tolerance`` of a measured record x(t).
    ``monotone_pieces``: first the record's reversals smaller than the tolerance are taken out (a
    running extreme that turns only when the record has turned back by the tolerance: the noise of
    a thermocouple in a hold is not a cooling, which bonds every neck, A13); then the fewest
    breakpoints that keep every row within the tolerance (Ramer-Douglas-Peucker)."""
    t = np.asarray(t, float)
    y = np.asarray(x, float).copy()
    if monotone_pieces:
        ext, direction = y[0], 0          # direction 0 until the record has moved by the tolerance
        for i in range(1, y.size):
            v = y[i]
            if direction == 0:
                if abs(v - ext) >= tolerance:
                    ext, direction = v, (1 if v > ext else -1)
            elif (v - ext) * direction > 0:
                ext = v                     # on along the present direction: the running extreme
            elif abs(v - ext) >= tolerance:
                ext, direction = v, -direction    # a turn larger than the tolerance: real
            y[i] = ext
    keep = np.zeros(y.size, bool)
    keep[[0, -1]] = True
    stack = [(0, y.size - 1)]
    while stack:                                      # Ramer-Douglas-Peucker, iterative
        a, b = stack.pop()
        if b - a < 2:
            continue
        line = y[a] + (y[b] - y[a]) * (t[a + 1:b] - t[a]) / (t[b] - t[a])
        dev = np.abs(y[a + 1:b] - line)
        k = int(np.argmax(dev))
        if dev[k] > tolerance:
            m = a + 1 + k
            keep[m] = True
            stack += [(a, m), (m, b)]
    return t[keep], y[keep]
