"""The calibration artefact of a loop run (``OUT/calibration.json``) and what it predicts.

:func:`write_calibration` stores the loop's final fit of the reduced model: the dataset (its
TOML's path and the powder it describes), the model (fitted parameters, effects), every value,
the uncertainties (lmfit's covariance of the varied parameters; emcee's samples when the loop
sampled the posterior), the residual scatter and the fit's problems. :func:`load_calibration`
reads it back as a :class:`Calibration`, which simulates a furnace program (:func:`read_program`)
and forecasts it with bands. The file's fields and the bands' meaning: docs/predict.md.
"""
from __future__ import annotations

import datetime
import functools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .. import schema
from .calibrate import Model, effects_of, predict_program
from .dataset import CURVE_KEYS, Dataset, _columns, curve_program, load_dataset, on_schedule

__all__ = ["Calibration", "write_calibration", "load_calibration", "read_program", "measured_on_program",
           "coverage", "program_times", "FORMAT", "VERSION", "MAX_SAMPLES", "FORECAST_COLUMNS", "BAND"]

FORMAT = "liggghts-sinter calibration"
VERSION = 1
MAX_SAMPLES = 2000            # rows of emcee's flat chain kept (thinned evenly)
PROGRAM_POINTS = 201          # times of a forecast: evenly over the program
BAND = (5.0, 95.0)            # percentiles of the bands
MAX_REFUSED = 0.1             # a forecast fails when the model refuses more than this fraction of the draws
#: the powder of the dataset, stored to check that its TOML still describes the calibrated one
POWDER_KEYS = ("material", "types", "diameters_um", "volume_fractions", "green_density")
REQUIRED_KEYS = ("format", "version", "dataset", "model", "values", "varied", "stderr", "covariance",
                 "residual_sigma", "problems", "failed", "samples")
#: columns of a forecast (one source: the CSV of ``predict``, the tests, the docs)
FORECAST_COLUMNS = ("time_s", "temperature_C", "pressure_MPa", "relative_density_fit", "relative_density_median",
                    "relative_density_p05", "relative_density_p95", "relative_density_pred_p05",
                    "relative_density_pred_p95", "grain_size_um_fit", "grain_size_um_median", "grain_size_um_p05",
                    "grain_size_um_p95")


def _finite_or_none(x):
    return float(x) if x is not None and np.isfinite(x) else None


def _powder(ds: Dataset) -> dict:
    return {"material": str(Path(ds.material).resolve()), "types": [int(t) for t in ds.types],
            "diameters_um": [float(d) for d in ds.diameters_um],
            "volume_fractions": [float(f) for f in ds.volume_fractions], "green_density": float(ds.green_density)}


def write_calibration(result, path) -> Path:
    """Write the calibration of ``result`` (:class:`~.select.LoopResult`) to ``path`` (JSON)."""
    fit = result.final
    res = fit.result
    names = list(res.var_names)
    covar = getattr(res, "covar", None)
    if covar is not None:
        covar = np.asarray(covar, float)
        if covar.shape != (len(names), len(names)) or not np.all(np.isfinite(covar)):
            covar = None
    samples = None
    if fit.samples is not None and len(fit.samples):
        s = fit.samples[names].to_numpy(float)
        stride = math.ceil(len(s) / MAX_SAMPLES)
        samples = {"names": names, "rows": s[::stride].tolist(), "chain_rows": len(s), "thinned_by": stride}
    problems = list(fit.problems) + [f"{k} not identified: {why}" for k, why in fit.unidentified.items()]
    ds = result.dataset
    doc = {
        "format": FORMAT, "version": VERSION, "created": datetime.datetime.now().isoformat(timespec="seconds"),
        "dataset": {"path": str(Path(ds.path).resolve()), "name": ds.name, "sigma": float(ds.sigma), **_powder(ds)},
        "fit_curves": list(result.fit_labels), "validate_curves": list(result.validate_labels),
        "model": {"kind": "reduced", "params": list(fit.model.params), "effects": list(fit.model.effects),
                  "label": fit.model.label},
        "values": {k: float(v) for k, v in fit.values.items()},
        "varied": names,
        "bounds": {k: [float(res.params[k].min), float(res.params[k].max)] for k in names},
        "stderr": {k: _finite_or_none(v) for k, v in fit.stderr.items()},
        "stderr_widened": {k: _finite_or_none(v) for k, v in (fit.stderr_widened or {}).items()},
        "covariance": covar.tolist() if covar is not None else None,
        "n_points": int(fit.n_points), "n_varys": int(fit.n_varys), "n_eff": _finite_or_none(fit.n_eff),
        "rss": float(fit.rss),
        "residual_sigma": float(np.sqrt(fit.rss / max(1, fit.n_points - fit.n_varys))),
        "problems": problems, "failed": bool(problems),
        "samples": samples,
    }
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(doc, indent=1, allow_nan=False) + "\n")
    return path


@dataclass(eq=False)
class Calibration:
    """A loop's final fit of the reduced model on its dataset, loaded (:func:`load_calibration`)."""
    dataset: Dataset
    model: Model
    values: dict                  # every parameter of the fit, fixed ones too
    names: list                   # the varied parameters: the order of covariance and samples
    covariance: np.ndarray | None # lmfit's (scaled by the reduced chi-square); None where it failed
    bounds: dict                  # varied parameter -> (lower, upper)
    residual_sigma: float         # sqrt(rss / (n - k)) of the fitted points [relative density]
    samples: np.ndarray | None = None    # emcee's flat chain, thinned (rows x names)
    widening: float = 1.0         # n / n_eff of the fitted points (A59): the covariance's factor for correlated points
    stderr: dict = field(default_factory=dict)
    stderr_widened: dict = field(default_factory=dict)
    problems: list = field(default_factory=list)
    fit_curves: tuple = ()
    path: Path | None = None

    @property
    def failed(self) -> bool:
        return bool(self.problems)

    @property
    def draw_covariance(self) -> np.ndarray | None:
        """The covariance the draws are made of: lmfit's widened by n / n_eff (A59), as the
        loop's widened 1-sigma."""
        return None if self.covariance is None else self.covariance * self.widening

    @functools.cached_property
    def system(self):
        return self.dataset.system()

    def effects(self, values: dict | None = None) -> dict:
        return effects_of(self.values if values is None else values, self.model.effects)

    def simulate(self, schedule, values: dict | None = None, times_s=None) -> pd.DataFrame:
        """The reduced model's curve of ``schedule`` at ``values`` (default the fit's), at
        ``times_s`` (default :func:`program_times`): the columns of ``simulate_reduced``, the
        measurement effects applied to ``relative_density``."""
        v = self.values if values is None else values
        t = program_times(schedule) if times_s is None else times_s
        return predict_program(schedule, self.system, v, self.effects(v), t)

    def parameter_draws(self, n: int, seed: int = 0) -> list[dict]:
        """``n`` full values dicts: rows of the posterior samples when there are any, else draws of
        a normal distribution of :attr:`draw_covariance` about the fit's values, clipped to the bounds."""
        rng = np.random.default_rng(seed)
        if self.samples is not None:
            rows = self.samples[rng.choice(len(self.samples), size=n, replace=n > len(self.samples))]
        elif self.covariance is not None:
            mean = np.array([self.values[k] for k in self.names])
            rows = rng.multivariate_normal(mean, self.draw_covariance, size=n, method="eigh")
            lo, hi = (np.array([self.bounds[k][i] for k in self.names]) for i in (0, 1))
            rows = np.clip(rows, lo, hi)
        else:
            raise ValueError("the fit has no covariance and no posterior samples: its uncertainty is unknown "
                             "(the loop with --posterior STEPS samples it)")
        return [dict(self.values, **{k: float(x) for k, x in zip(self.names, row)}) for row in rows]

    def outside(self, schedule) -> list[str]:
        """Sentences: where ``schedule`` leaves the fitted curves' temperatures and pressures (the
        forecast extrapolates there)."""
        fitted = [c for c in self.dataset.curves if c.label in self.fit_curves]
        if not fitted:
            return []
        T = [c.schedule.temperature_points[1] for c in fitted]
        P = [c.schedule.pressure_points[1] for c in fitted]
        lo, hi = min(x.min() for x in T), max(x.max() for x in T)
        p_lo, p_hi = min(x.min() for x in P), max(x.max() for x in P)
        t, p = schedule.temperature_points[1], schedule.pressure_points[1]
        out = []
        if t.max() > hi or t.min() < lo:
            out.append(f"the program's temperatures ({t.min():g} .. {t.max():g} degC) leave the fitted curves' "
                       f"({lo:g} .. {hi:g} degC)")
        if p.max() > p_hi or p.min() < p_lo:
            out.append(f"the program's pressures ({p.min():g} .. {p.max():g} MPa) leave the fitted curves' "
                       f"({p_lo:g} .. {p_hi:g} MPa)")
        return out

    @property
    def draws_source(self) -> str:
        return "posterior samples (emcee)" if self.samples is not None else \
            f"normal of the fit's covariance widened by n/n_eff = {self.widening:.3g}"

    def forecast(self, schedule, draws: int = 200, seed: int = 0, times_s=None) -> pd.DataFrame:
        """:data:`FORECAST_COLUMNS` of ``schedule``: the curve at the fit's values (``_fit``), the
        median and BAND percentiles across ``draws`` parameter draws (the parameter band) and, of
        the relative density, the predictive band (``_pred_``): each draw's curve plus a normal
        residual of the fit's residual_sigma per point. ValueError when the model refuses more
        than MAX_REFUSED of the draws."""
        t = program_times(schedule) if times_s is None else np.asarray(times_s, float)
        best = self.simulate(schedule, times_s=t)
        rho, grain, refused = [], [], 0
        for v in self.parameter_draws(draws, seed):
            try:
                m = self.simulate(schedule, v, t)
            except ValueError as exc:
                if not str(exc).startswith("reduced model:"):
                    raise
                refused += 1
                continue
            rho.append(m.relative_density.to_numpy())
            grain.append(m.grain_size_um.to_numpy())
        if refused > MAX_REFUSED * draws:
            raise ValueError(f"the reduced model refused {refused} of {draws} parameter draws on this program: "
                             "no forecast")
        rho, grain = np.array(rho), np.array(grain)
        noise = np.random.default_rng([seed, 1]).normal(0.0, self.residual_sigma, rho.shape)
        q = [BAND[0], 50.0, BAND[1]]
        r05, r50, r95 = np.percentile(rho, q, axis=0)
        p05, _, p95 = np.percentile(rho + noise, q, axis=0)
        g05, g50, g95 = np.percentile(grain, q, axis=0)
        out = pd.DataFrame(dict(zip(FORECAST_COLUMNS, (
            t, best.temperature_C.to_numpy(), np.asarray(schedule.pressure_MPa(t), float),
            best.relative_density.to_numpy(), r50, r05, r95, p05, p95, best.grain_size_um.to_numpy(), g50, g05, g95))))
        out.attrs.update(draws=len(rho), refused=refused, source=self.draws_source, residual_sigma=self.residual_sigma)
        return out


def program_times(schedule) -> np.ndarray:
    return np.linspace(0.0, schedule.end_s, PROGRAM_POINTS)


# --- reading the file back --------------------------------------------------------------------

def _refuse(path, why: str):
    raise ValueError(f"{path}: {why}")


def load_calibration(path, accept_failed: bool = False) -> Calibration:
    """The calibration of ``path`` (:func:`write_calibration`), its dataset loaded from its TOML.
    ValueError (one line naming the file) for a missing or unreadable file, not JSON, another
    format or version, missing or bad keys, a dataset that no longer describes the calibrated
    powder, and a failed fit (unless ``accept_failed``)."""
    path = Path(path)
    what = "a calibration file (calibration.json of liggghts-sinter loop --out)"
    if path.is_dir():
        _refuse(path, f"is a folder; give {what}")
    if not path.is_file():
        _refuse(path, f"no such file; expected {what}")
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        _refuse(path, f"not JSON ({exc}); expected {what}")
    except OSError as exc:
        _refuse(path, f"cannot be read ({exc.strerror or exc})")
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        found = doc.get("format") if isinstance(doc, dict) else type(doc).__name__
        _refuse(path, f"not a liggghts-sinter calibration (format {found!r}, expected {FORMAT!r})")
    if doc.get("version") != VERSION:
        _refuse(path, f"calibration version {doc.get('version')!r}; this liggghts-sinter reads version {VERSION}")
    missing = [k for k in REQUIRED_KEYS if k not in doc]
    if missing:
        _refuse(path, f"missing key(s) {', '.join(missing)}")
    if doc["failed"] and not accept_failed:
        _refuse(path, f"the fit failed ({'; '.join(doc['problems']) or 'marked failed'}): no prediction from it; "
                      "calibrate again (see the loop's report.md)")
    try:
        names, values = list(doc["varied"]), {str(k): float(v) for k, v in doc["values"].items()}
        absent = [k for k in names if k not in values or k not in doc["bounds"]]
        if absent:
            raise ValueError(f"varied parameter(s) {', '.join(absent)} without a value or bounds")
        cov = None if doc["covariance"] is None else np.array(doc["covariance"], float)
        if cov is not None and cov.shape != (len(names), len(names)):
            raise ValueError(f"covariance is {cov.shape}, not {len(names)} x {len(names)} (the varied parameters)")
        samples = None
        if doc["samples"] is not None:
            samples = np.array(doc["samples"]["rows"], float)
            if doc["samples"]["names"] != names or samples.ndim != 2 or samples.shape[1] != len(names) or not len(samples):
                raise ValueError("samples do not have one column per varied parameter")
        model = Model(tuple(doc["model"]["params"]), tuple(doc["model"]["effects"]))
        bounds = {k: tuple(map(float, doc["bounds"][k])) for k in names}
        sigma = float(doc["residual_sigma"])
        n_eff = doc.get("n_eff")
        widening = max(1.0, float(doc["n_points"]) / float(n_eff)) if n_eff else 1.0
        dpath, dname = Path(doc["dataset"]["path"]), doc["dataset"]["name"]
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        _refuse(path, f"bad contents: {exc!s}" if not isinstance(exc, KeyError) else f"missing key {exc}")
    if not all(np.isfinite(list(values.values()))) or not np.isfinite(sigma) or \
            (cov is not None and not np.all(np.isfinite(cov))) or (samples is not None and not np.all(np.isfinite(samples))):
        _refuse(path, "bad contents: values, covariance and samples must be finite numbers")
    try:
        ds = load_dataset(dpath)
    except ValueError as exc:
        _refuse(path, f"its dataset cannot be loaded: {exc}")
    if ds.name != dname:
        _refuse(path, f"its dataset {dpath} is now {ds.name!r}, not the calibrated {dname!r}")
    now = _powder(ds)
    changed = [k for k in POWDER_KEYS if k in doc["dataset"] and doc["dataset"][k] != now[k]]
    if changed:
        was = doc["dataset"]
        _refuse(path, f"its dataset {dpath} has changed {', '.join(changed)} since the calibration "
                      f"({', '.join(f'{k} {was[k]!r} -> {now[k]!r}' for k in changed)}): calibrate again")
    return Calibration(ds, model, values, names, cov, bounds, sigma, samples, widening, stderr=dict(doc["stderr"]),
                       stderr_widened=dict(doc.get("stderr_widened") or {}), problems=list(doc["problems"]),
                       fit_curves=tuple(doc.get("fit_curves", ())), path=path)


# --- the programs to predict, and measured curves on them ------------------------------------

#: a program file's keys and their meaning (the curve keys of a dataset that are its program)
PROGRAM_FILE_KEYS = {k: CURVE_KEYS[k][1] for k in schema.ProgramTable.model_fields} | \
    {"file": 'the measured furnace record of program = "measured" (CSV: time_s, temperature_C[, pressure_MPa]), '
             "relative to this file"}


def read_program(path):
    """The furnace program of a PROGRAM.toml (a dataset curve's program keys at the top level: a
    ramp, a hold, segments, or ``program = "measured"`` with ``file`` a furnace record) as a
    :class:`~.schedule.Schedule`. ValueError naming the file and the key."""
    from ..readers.common import ReadError
    from ..readers.measured import read_furnace_record
    path = Path(path)
    doc = schema.read_toml(path, "furnace program")
    c = schema.validate(path, "program", schema.ProgramFile, doc, PROGRAM_FILE_KEYS)
    data = None
    if "file" in c:
        if c.get("program") != "measured":
            _refuse(path, f"file {c['file']!r} is the record of a measured program: add program = \"measured\" "
                          "(or remove file)")
        csv = (path.parent / c.pop("file")).resolve()
        if not csv.is_file():
            _refuse(path, f"file {csv.name!r}: no such furnace record ({csv})")
        try:
            data = read_furnace_record(csv)
        except ReadError as exc:
            raise ValueError(str(exc)) from None
    schedule, _, _ = curve_program(path, "program", c, data)
    return schedule


def measured_on_program(csv, program_path, schedule) -> pd.DataFrame:
    """A measured curve (CSV of a dataset curve) on the program it was measured under: its
    points' process times (from the temperature on a rising ramp where the CSV has none),
    checked to lie on the program (as a dataset's curves)."""
    from ..readers.common import ReadError
    from ..readers.measured import read_measured_curve
    csv = Path(csv)
    try:
        df = read_measured_curve(csv)
    except ReadError as exc:
        raise ValueError(str(exc)) from None
    kind = "measured" if schedule.record_tolerance_K is not None else "ramp"
    return on_schedule(df, csv, Path(program_path), csv.stem, schedule, kind, "pressure_MPa" in _columns(csv))


def coverage(band: pd.DataFrame, measured) -> dict:
    """The fraction of ``measured`` relative densities (one per row of ``band``, a forecast at
    their times) inside the predictive band and inside the parameter band."""
    rho = np.asarray(measured, float)
    pred = (rho >= band.relative_density_pred_p05) & (rho <= band.relative_density_pred_p95)
    par = (rho >= band.relative_density_p05) & (rho <= band.relative_density_p95)
    return {"n": int(rho.size), "predictive": float(np.mean(pred)), "parameter": float(np.mean(par)),
            "rmse_fit": float(np.sqrt(np.mean((band.relative_density_fit.to_numpy() - rho) ** 2)))}
