"""A process schedule: furnace temperature [°C] and punch pressure [MPa] as piecewise-linear
functions of process time [s] (0 MPa = pressureless).

Built from breakpoints (:class:`Schedule` ``(times_s, temperature_C, pressure_MPa)``, the
pressure either one value per breakpoint or a separate ``pressure_points`` list of (t_s, p_MPa)) or
by :meth:`Schedule.constant_rate`. After the last breakpoint every value stays at its last one.
:meth:`Schedule.write_liggghts_programs` writes the ``file`` programs of fix sinter/temperature and
fix sinter/press (``units process``: ``time_min T_C`` / ``time_min p_MPa`` lines, A31).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["Schedule", "Segment"]

KELVIN = 273.15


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
        """Ramp T_start -> T_end at |rate| (heating or cooling), then hold, at constant pressure."""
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
