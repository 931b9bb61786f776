"""Generated bad values (hypothesis) for every reader of a file the user writes and for every
checked option of every subcommand: wrong types, signs, units off by 1e3 and 1e9, NaN and inf,
empty and binary files, folders, byte-order marks, other delimiters and decimal commas. Each is
accepted within the schema's ranges or refused with one line naming the file (the option) and
never a traceback, within a time limit. Small example counts: the whole file runs in seconds."""
import contextlib
import io
import re
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from liggghts_sinter import materials, schema
from liggghts_sinter.__main__ import SUBCOMMANDS, _Parser, _Range, main as cli
from liggghts_sinter.loop.dataset import load_dataset
from liggghts_sinter.readers import ReadError, read_diameters, read_measured, read_sizes_csv
from liggghts_sinter.readers.measured import read_measured_curve
from harness import REPO

SETTINGS = settings(max_examples=25, deadline=2000, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
NIAL = REPO / "examples" / "materials" / "nial_al2o3.toml"
ALUMINA_DS = REPO / "examples" / "measured" / "alumina"

# cells and values a careless user types
BAD_TEXT = st.sampled_from(["", "abc", "nan", "NaN", "inf", "-inf", "0,6", "1.000,5", "5K", "97.55 %", "0x10", "1e",
                            "--", "None", "null", "\u00a0", "1e400", "-0", "true"])
FACTORS = st.sampled_from([-1.0, 0.0, 1e-9, 1e-3, 1e-2, 1e2, 1e3, 1e6, 1e9, 1e300])


def _one_line(text: str, start: str) -> None:
    assert "\n" not in text.strip() and text.startswith(start), text
    assert "Traceback" not in text


# --- readers ------------------------------------------------------------------------------------

def _csv(draw, header: list, row: list) -> bytes:
    """A CSV of a valid header and rows with one cell made bad, in some spelling."""
    rows = [list(row) for _ in range(draw(st.integers(1, 4)))]
    i, j = draw(st.integers(0, len(rows) - 1)), draw(st.integers(0, len(header) - 1))
    value = draw(st.one_of(BAD_TEXT, FACTORS.map(lambda f: f"{float(row[j]) * f:g}")))
    rows[i][j] = value
    sep = draw(st.sampled_from([",", ",", ";", "\t"]))
    text = "\n".join(sep.join(r) for r in [header, *rows]) + "\n"
    data = text.encode()
    kind = draw(st.sampled_from(["plain", "plain", "bom", "crlf", "binary", "empty", "cut"]))
    if kind == "bom":
        data = b"\xef\xbb\xbf" + data
    elif kind == "crlf":
        data = data.replace(b"\n", b"\r\n")
    elif kind == "binary":
        data = draw(st.binary(min_size=1, max_size=64)) + b"\x00\xff"
    elif kind == "empty":
        data = b""
    elif kind == "cut":
        data = data[:draw(st.integers(0, max(0, len(data) - 1)))]
    return data


@st.composite
def measured_files(draw):
    return _csv(draw, ["time_s", "temperature_C", "relative_density", "pressure_MPa"], ["60", "1010", "0.61", "0"])


@st.composite
def sizes_files(draw):
    return _csv(draw, ["id", "type", "diameter_um"], ["1", "2", "3.5"])


def _check_values(df, specs):
    for col, spec in specs.items():
        if col in df:
            values = df[col].to_numpy(dtype=float)
            values = values[~np.isnan(values)] if col == "time_s" else values
            assert all(spec.ok(x) for x in values), (col, values)


@SETTINGS
@given(data=measured_files())
def test_measured_csv_readers(data):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "m.csv"
        path.write_bytes(data)
        for read in (read_measured_curve, lambda p: read_measured(p, heating_rate_C_per_min=10.0)):
            try:
                df = read(path)
            except ReadError as exc:
                _one_line(str(exc), str(path))
                continue
            _check_values(df.rename(columns={"rho_rel": "relative_density", "T_C": "temperature_C"}), schema.MEASURED)


@SETTINGS
@given(data=sizes_files())
def test_sizes_csv_reader(data):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "sizes.csv"
        path.write_bytes(data)
        try:
            df = read_sizes_csv(path)
        except ReadError as exc:
            _one_line(str(exc), str(path))
            return
        _check_values(df, schema.SIZES)


@SETTINGS
@given(lines=st.lists(st.one_of(BAD_TEXT, FACTORS.map(lambda f: f"{3.5 * f:g}"), st.just("3.5")), min_size=0, max_size=5),
       bom=st.booleans())
def test_diameters_reader(lines, bom):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "d.txt"
        path.write_text(("\ufeff" if bom else "") + "\n".join(lines))
        try:
            values = read_diameters(path)
        except ReadError as exc:
            _one_line(str(exc), str(path))
            return
        assert all(schema.DIAMETER_UM.ok(x) for x in values)


def test_readers_refuse_a_folder(tmp_path):
    for read in (read_measured_curve, read_measured, read_sizes_csv, read_diameters):
        with pytest.raises(ReadError, match="is a folder"):
            read(tmp_path)


# --- TOML files: dataset descriptions, material tables ----------------------------------------------

def _toml_value(draw, old: str) -> str:
    """A bad replacement for the TOML value ``old``: another type, NaN/inf, or the number scaled."""
    other = draw(st.sampled_from(["nan", "inf", "-inf", '"text"', "true", "[1.0, 2.0]", "{a = 1}", "[]", '""']))
    try:
        number = float(old)
    except ValueError:
        return other
    return draw(st.one_of(st.just(other), FACTORS.map(lambda f: repr(number * f))))


MUST_FAIL = re.compile(r'^(nan|inf|-inf|"text"|true|\{a = 1\}|\[\]|"")$')


DATASET_KEYS = ["types", "diameters_um", "green_density", "noise", "kind", "material", "T_start_C", "T_end_C",
                "rate_K_per_min", "file", "label"]


@SETTINGS
@given(data=st.data())
def test_dataset_description(data):
    key = data.draw(st.sampled_from(DATASET_KEYS))
    with tempfile.TemporaryDirectory() as d:
        ds = Path(d) / "ds"
        shutil.copytree(ALUMINA_DS, ds)
        path = ds / "dataset.toml"
        text = path.read_text().replace("../../materials/alumina.toml", (REPO / "examples/materials/alumina.toml").as_posix())
        m = re.search(rf"^{key} = (.*?)(\s+#.*)?$", text, flags=re.M)
        old = m.group(1).strip("[]") if m else "1.0"
        new = _toml_value(data.draw, old)
        text = text[:m.start()] + f"{key} = {new}" + text[m.end():] if m else text + f"{key} = {new}\n"
        path.write_text(text)
        try:
            load_dataset(path)
        except ValueError as exc:
            _one_line(str(exc), str(ds))
            return
        assert not MUST_FAIL.match(new) or key == "label" and new == '"text"', (key, new)


MATERIAL_KEYS = ["E", "nu", "density", "expansion", "Omega", "D0", "dH", "delta", "gamma", "psi", "Tact", "drive",
                 "restitution", "friction", "neck_floor", "id", "mixing"]


@SETTINGS
@given(data=st.data())
def test_material_table(data):
    key = data.draw(st.sampled_from(MATERIAL_KEYS))
    text = NIAL.read_text()
    lines = [m for m in re.finditer(rf"^{key} = (\S+)", text, flags=re.M)]
    m = lines[data.draw(st.integers(0, len(lines) - 1))]
    new = _toml_value(data.draw, m.group(1))
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "t.toml"
        path.write_text(text[:m.start()] + f"{key} = {new}" + text[m.end():])
        try:
            table = materials.load(path)
        except ValueError as exc:
            _one_line(str(exc), str(path))
            assert key in str(exc) or "ids must be" in str(exc), str(exc)
            return
        assert not MUST_FAIL.match(new), (key, new)
        spec = schema.SINTER_SPECS.get(key)
        if spec is not None:            # what the table gives is within the plugin's ranges
            assert all(spec.ok(t.values[key]) for t in table.particle_types)


# --- every checked option of every subcommand -------------------------------------------------------

def _base_argv(name: str, tmp: Path) -> list:
    """Valid positional arguments and required options of each subcommand."""
    run = tmp / "run"
    run.mkdir(exist_ok=True)
    (tmp / "f.csv").write_text("type,diameter_um\n1,2.0\n")
    out = ["--out", str(tmp / "out")]
    cal, program = tmp / "calibration.json", tmp / "program.toml"      # read only by the (stubbed) work
    cal.write_text("{}\n")
    program.write_text("T_start_C = 20.0\n")
    return {"generate": [*out, "--materials", str(NIAL)], "pair": [str(run)], "sizes": [str(tmp / "f.csv")],
            "materials": [str(NIAL), "--out", str(tmp / "m.in")], "report": [str(run), *out],
            "fig": [str(run), "fig12a", *out], "compare": [str(run), "--measured", str(tmp / "f.csv"), *out], "vtk": [str(run), "--all", *out],
            "watch": [str(tmp / "log.lammps")], "loop": [str(ALUMINA_DS / "dataset.toml"), *out],
            "predict": [str(cal), "--program", str(program), *out], "design": [str(cal), "--target-density", "0.9", *out]}[name]


def _ranged_options():
    """(subcommand, option, its _Range) of every number the command line checks."""
    found = []
    for name, (add, _) in SUBCOMMANDS.items():
        p = _Parser(prog=name)
        add(p)
        for a in p._actions:
            if isinstance(a.type, _Range) and a.option_strings:
                found.append((name, a.option_strings[0], a.type))
    return found


RANGED = _ranged_options()


def _bad_number(draw, r: _Range) -> str:
    choices = [st.sampled_from(["nan", "inf", "-inf", "abc", "", "1,5", "5K", "0x10"])]
    if r.lo is not None:
        choices.append(st.floats(1e-6, 1e9).map(lambda d: f"{r.lo - d:g}" if r.lo - d < r.lo else "-1e9"))
        if r.lo_open:
            choices.append(st.just(f"{r.lo:g}"))
    if r.hi is not None:
        choices.append(st.sampled_from([1e3, 1e9, 1e300]).map(lambda f: f"{max(abs(r.hi), 1.0) * f * 1.5:g}"))
    if r.integer:
        choices.append(st.just("2.5"))
    return draw(st.one_of(*choices))


@pytest.fixture
def no_work(monkeypatch):
    """Each subcommand's work replaced by a stub: a value the parser lets through fails the test at
    once instead of starting a run with it."""
    for name, (add, _) in list(SUBCOMMANDS.items()):
        monkeypatch.setitem(SUBCOMMANDS, name, (add, lambda args: 99))


@pytest.mark.timeout(120)
@settings(max_examples=60, deadline=2000, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_every_checked_option_refuses_a_bad_value(tmp_path, no_work, data):
    name, option, r = data.draw(st.sampled_from(RANGED))
    value = _bad_number(data.draw, r)
    argv = [name, *_base_argv(name, tmp_path), f"{option}={value}"]
    err, out = io.StringIO(), io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(out):
        code = cli(argv)
    lines = [line for line in err.getvalue().splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("ERROR: "), (argv, code, lines)
    assert option in lines[0], (option, lines[0])
    assert not (tmp_path / "out").exists()


def test_options_cover_every_subcommand():
    """every subcommand with a number among its options has them checked (the list above is not empty)"""
    assert {n for n, _, _ in RANGED} >= {"generate", "sizes", "report", "fig", "compare", "vtk", "watch", "loop"} - {"vtk"}
    assert len(RANGED) >= 40


PATH_ARGS = {   # subcommand -> (index of the path argument in its base argv, what it must be)
    "generate": [(1, "folder out")], "pair": [(0, "folder in")], "sizes": [(0, "file in")],
    "materials": [(0, "file in"), (2, "file out")], "report": [(0, "folder in"), (2, "folder out")],
    "fig": [(0, "folder in"), (3, "folder out")], "compare": [(0, "folder in"), (2, "file in"), (4, "folder out")],
    "vtk": [(0, "folder in"), (3, "folder out")], "watch": [(0, "log")], "loop": [(0, "file in"), (2, "folder out")],
    "predict": [(0, "file in"), (2, "file in"), (4, "folder out")], "design": [(0, "file in"), (4, "folder out")],
}


@settings(max_examples=40, deadline=2000, derandomize=True, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_every_path_is_checked_before_any_work(tmp_path, no_work, data):
    name = data.draw(st.sampled_from(sorted(PATH_ARGS)))
    index, kind = data.draw(st.sampled_from(PATH_ARGS[name]))
    argv = _base_argv(name, tmp_path)
    (tmp_path / "a_file").write_text("x\n")
    bad = {"folder out": [tmp_path / "a_file", tmp_path / "a_file" / "sub"],
           "file out": [tmp_path, tmp_path / "a_file" / "sub.in"],
           "folder in": [tmp_path / "a_file", tmp_path / "missing"],
           "file in": [tmp_path, tmp_path / "missing.toml"], "log": [tmp_path]}[kind]
    argv[index] = str(data.draw(st.sampled_from(bad)))
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        code = cli([name, *argv])
    lines = [line for line in err.getvalue().splitlines() if line.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("ERROR: "), (name, argv, code, lines)
    assert argv[index] in lines[0], lines[0]
    assert not (tmp_path / "out").exists()


@SETTINGS
@given(kind=st.sampled_from(["binary", "bom", "empty", "folder", "text", "cut"]), junk=st.binary(max_size=64),
       which=st.sampled_from(["material", "dataset", "cluster"]))
def test_toml_files_that_are_not_what_they_should_be(kind, junk, which):
    """a material table, dataset description or cluster config that is binary, empty, a folder,
    cut off or other text: one line naming the file; a byte-order mark before a valid file is no problem"""
    from liggghts_sinter.loop.runner import read_cluster_config
    source = {"material": NIAL, "dataset": ALUMINA_DS / "dataset.toml",
              "cluster": REPO / "examples" / "cluster" / "slurm.toml"}[which]
    load = {"material": materials.load, "dataset": load_dataset, "cluster": read_cluster_config}[which]
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "f.toml"
        text = source.read_bytes().replace(b"../../materials/", (REPO / "examples/materials").as_posix().encode() + b"/")
        if which == "dataset":
            for csv in ALUMINA_DS.glob("*.csv"):
                shutil.copy(csv, d)
        data = {"binary": junk + b"\xff\x00", "bom": b"\xef\xbb\xbf" + text, "empty": b"", "text": junk.hex().encode(),
                "cut": text[:len(junk) * 40]}.get(kind)
        if kind == "folder":
            path.mkdir()
        else:
            path.write_bytes(data)
        try:
            load(path)
        except ValueError as exc:
            _one_line(str(exc), str(path))
            return
        assert kind in ("bom", "cut"), kind


@st.composite
def dilatometer_files(draw):
    return _csv(draw, ["time_s", "temperature_C", "dL_um"], ["60", "1010", "-1.5"])


@SETTINGS
@given(data=dilatometer_files(), L0=st.one_of(st.just(12.0), FACTORS.map(lambda f: 12.0 * f)))
def test_dilatometer_reader(data, L0):
    """a raw dilatometer record (its own reader: instruments export ';' and tabs too) and its L0"""
    from liggghts_sinter.readers.dilatometer import read_dilatometer
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "dil.csv"
        path.write_bytes(data)
        try:
            df = read_dilatometer(path, L0, 0.6)
        except ReadError as exc:
            _one_line(str(exc), str(path))
            return
        assert np.isfinite(df[["time_s", "temperature_C", "relative_density"]].to_numpy()).all()
        _check_values(df, {"relative_density": schema.RELATIVE_DENSITY})
