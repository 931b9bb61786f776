"""The bad inputs of issue 32, each one `ERROR:` line naming the problem and exit code 2, before
any work: files the user writes (dataset, material table, measured CSV) and command-line values
(ranges, paths, option combinations), on the `main(argv)` of the command line, in-process."""
import os
import re
import shutil
import time
from pathlib import Path

import pytest

from liggghts_sinter.__main__ import main as cli
from harness import REPO

ALUMINA_DS = REPO / "examples" / "measured" / "alumina"
NIAL = REPO / "examples" / "materials" / "nial_al2o3.toml"
QUICK = ["--max-effects", "0", "--max-nfev", "20", "--dem-confirm", "0"]


def dataset(tmp_path, edit=lambda t: t):
    """The alumina example copied to tmp_path (material path absolute), edited by ``edit``."""
    d = tmp_path / "ds"
    shutil.copytree(ALUMINA_DS, d)
    text = (d / "dataset.toml").read_text().replace("../../materials/alumina.toml",
                                                    (REPO / "examples/materials/alumina.toml").as_posix())
    (d / "dataset.toml").write_text(edit(text))
    return d / "dataset.toml"


def material(tmp_path, old, new):
    text = NIAL.read_text()
    assert old in text, old
    path = tmp_path / "nial.toml"
    path.write_text(text.replace(old, new, 1))
    return path


def three_at_20(tmp_path):
    return dataset(tmp_path, lambda t: t.replace("rate_K_per_min = 5.0", "rate_K_per_min = 20.0")
                   .replace("rate_K_per_min = 10.0", "rate_K_per_min = 20.0"))


def one_row(tmp_path):
    ds = dataset(tmp_path)
    csv = ds.parent / "alumina_5Cpm.csv"
    csv.write_text("\n".join(csv.read_text().splitlines()[:2]) + "\n")
    return ds


def not_a_log(tmp_path):
    (tmp_path / "notes.txt").write_text("a text file\nnot a log\n")
    return tmp_path / "notes.txt"


def banner_only(tmp_path):
    (tmp_path / "log.lammps").write_text("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)\n")
    return tmp_path / "log.lammps"


def generate(tmp_path, *args):
    return ["generate", "--out", str(tmp_path / "g"), "--materials", str(NIAL), "--no-compact", *args]


def loop(ds, tmp_path, *args):
    return ["loop", str(ds), "--out", str(tmp_path / "o"), *args]


# case id -> (argv of tmp_path, words the ERROR line has)
CASES = {
    "dataset-types-not-a-list": (lambda p: loop(dataset(p, lambda t: t.replace("types = [1]", "types = 1")), p, *QUICK),
                                 ["types must be a list of integers", "got 1"]),
    "dataset-diameters-not-a-list": (lambda p: loop(dataset(p, lambda t: t.replace("diameters_um = [0.3]", "diameters_um = 3.97")),
                                                    p, *QUICK), ["diameters_um must be a list of numbers", "got 3.97"]),
    "dataset-file-a-number": (lambda p: loop(dataset(p, lambda t: t.replace('file = "alumina_5Cpm.csv"', "file = 1400")), p, *QUICK),
                              ["[[curve]] 1 file = 1400", "text in quotes"]),
    "dataset-noise-1e300": (lambda p: loop(dataset(p, lambda t: t.replace("noise = 0.005", "noise = 1e300")), p, *QUICK),
                            ["noise = 1e+300 is outside (0, 0.1]"]),
    "dataset-noise-percent": (lambda p: loop(dataset(p, lambda t: t.replace("noise = 0.005", "noise = 0.5")), p, *QUICK),
                              ["noise = 0.5 is outside (0, 0.1]", "a value in percent?"]),
    "dataset-T-end-1e300": (lambda p: loop(dataset(p, lambda t: t.replace("T_end_C = 1525.0", "T_end_C = 1e300", 1)), p, *QUICK),
                            ["T_end_C = 1e+300 is outside (-273.15, 4726.85] degC"]),
    "dataset-curve-a-folder": (lambda p: loop(dataset(p, lambda t: t.replace('file = "alumina_5Cpm.csv"', 'file = "."')), p, *QUICK),
                               ["file '.' is a folder"]),
    "dataset-one-data-row": (lambda p: loop(one_row(p), p, *QUICK), ["'5 C/min' (1)", "fewer than 5 points"]),
    "dataset-green-percent": (lambda p: loop(dataset(p, lambda t: t.replace("green_density = 0.587", "green_density = 58.7")),
                                             p, *QUICK), ["green_density = 58.7 is outside [0.3, 0.95)", "percent?"]),
    "loop-max-nfev-1": (lambda p: loop(dataset(p), p, "--max-nfev", "1", "--dem-confirm", "0"),
                        ["argument --max-nfev: 1 is outside", "[10, 1e+07]"]),
    "loop-fit-and-validate": (lambda p: loop(dataset(p), p, "--fit", "5 C/min,10 C/min", "--validate", "10 C/min", *QUICK),
                              ["10 C/min both fitted (--fit) and held out (--validate)"]),
    "loop-fit-ambiguous-rate": (lambda p: loop(three_at_20(p), p, "--fit", "20", *QUICK),
                                ["3 curves have the rate 20 K/min", "name the curve by its label"]),
    "loop-validate-blocks-ignored": (lambda p: loop(dataset(p), p, "--fit", "5,10,20", "--validate-blocks", "2", *QUICK),
                                     ["--validate-blocks applies with fewer than three fitted curves; 3 are fitted"]),
    "loop-fit-twice": (lambda p: loop(dataset(p), p, "--fit", "5,5", *QUICK), ["--fit names 5 more than once"]),
    "loop-max-effects-negative": (lambda p: loop(dataset(p), p, "--max-effects", "-1", "--dem-confirm", "0"),
                                  ["argument --max-effects: -1 is outside"]),
    "loop-posterior-negative": (lambda p: loop(dataset(p), p, "--posterior", "-5", "--dem-confirm", "0"),
                                ["argument --posterior: -5 is outside"]),
    "loop-out-a-file": (lambda p: ["loop", str(dataset(p)), "--out", str(p / "ds" / "alumina_5Cpm.csv"), *QUICK],
                        ["argument --out", "exists and is not a folder"]),
    "loop-out-under-a-file": (lambda p: ["loop", str(dataset(p)), "--out", str(p / "ds" / "dataset.toml" / "o"), *QUICK],
                              ["argument --out", "is a file, so no folder can be made in it"]),
    "loop-a-csv": (lambda p: ["loop", str(ALUMINA_DS / "alumina_5Cpm.csv"), "--out", str(p / "o"), *QUICK],
                   ["alumina_5Cpm.csv: a data file, not the dataset description", "[[curve]]", "docs/loop-data.md"]),
    "loop-liggghts-missing": (lambda p: loop(dataset(p), p, "--liggghts", "build/nope/liggghts"),
                              ["argument --liggghts", "no such file", "--dem-confirm 0 skips it"]),
    "loop-liggghts-without-dem": (lambda p: loop(dataset(p), p, "--liggghts", shutil.which("true"), "--dem-seeds", "5", *QUICK),
                                  ["--liggghts, --dem-seeds apply to the DEM stage, which --dem-confirm 0 leaves out"]),
    "generate-ncell-without-compaction": (lambda p: generate(p, "--ncell", "4", "--np", "2"),
                                          ["--no-compact makes the loose packing only: --np, --ncell need the compaction"]),
    "materials-omega": (lambda p: ["materials", str(material(p, "Omega = 1.20e-29", "Omega = 12")), "--out", str(p / "m.in")],
                        ["[types.NiAl] Omega = 12 is outside (0, 1e-27] m^3", "A^3?"]),
    "materials-tact": (lambda p: ["materials", str(material(p, "Tact = 956.15", "Tact = 1e9")), "--out", str(p / "m.in")],
                       ["[types.NiAl] Tact = 1e+09 is outside (0, 5000] K"]),
    "materials-d0": (lambda p: ["materials", str(material(p, "D0 = 2.55e-5", "D0 = 2.55e20")), "--out", str(p / "m.in")],
                     ["[types.NiAl] D0 = 2.55e+20 is outside (0, 1e+12] m^2/s"]),
    "materials-delta": (lambda p: ["materials", str(material(p, "delta = 0.5e-9", "delta = 0.5")), "--out", str(p / "m.in")],
                        ["[types.NiAl] delta = 0.5 is outside (0, 1e-08] m", "a value in nm?"]),
    "materials-E-in-GPa": (lambda p: ["materials", str(material(p, "E = 183e9", "E = 183")), "--out", str(p / "m.in")],
                           ["[types.NiAl] E = 183 is outside [1e+08, 1e+13] Pa", "a value in GPa?"]),
    "materials-out-a-folder": (lambda p: ["materials", str(NIAL), "--out", str(p)], ["argument --out", "is a folder"]),
    "generate-scale-negative": (lambda p: generate(p, "--scale", "-1"), ["argument --scale: -1 is outside", "(0, 100]"]),
    "generate-scale-1e6": (lambda p: generate(p, "--scale", "1e6"), ["argument --scale: 1e6 is outside"]),
    "generate-scale-0": (lambda p: generate(p, "--scale", "0"), ["argument --scale: 0 is outside"]),
    "generate-phi-1-5": (lambda p: generate(p, "--phi", "1.5"), ["argument --phi: 1.5 is outside", "(0, 0.9]"]),
    "generate-phi-loose-0": (lambda p: generate(p, "--phi-loose", "0"), ["argument --phi-loose: 0 is outside"]),
    "generate-mass-scale-negative": (lambda p: generate(p, "--mass-scale", "-1"), ["argument --mass-scale: -1 is outside"]),
    "generate-out-a-file": (lambda p: ["generate", "--out", str(NIAL), "--no-compact"], ["argument --out", "not a folder"]),
    "generate-phi-start-ignored": (lambda p: generate(p, "--phi-start", "0.6"), ["--phi-start applies with --dense"]),
    "generate-jam-pressure-ignored": (lambda p: generate(p, "--jam-pressure", "1e6"), ["--jam-pressure applies with --dense"]),
    "generate-jam-pressure-force-biased": (lambda p: generate(p, "--dense", "--jam-pressure", "1e6"),
                                           ["--jam-pressure applies with --dense --packer liggghts only"]),
    "generate-np-force-biased": (lambda p: ["generate", "--out", str(p / "g"), "--materials", str(NIAL), "--dense",
                                            "--np", "2", "--liggghts", shutil.which("true")],
                                 ["--liggghts, --np apply to --packer liggghts only", "without LIGGGHTS"]),
    "watch-a-folder": (lambda p: ["watch", str(p), "--wait", "1"], ["argument LOG", "is a folder"]),
    "watch-not-a-log": (lambda p: ["watch", str(not_a_log(p)), "--wait", "0.5", "--poll", "0.1"],
                        ["notes.txt is not a LIGGGHTS log"]),
    "watch-log-stopped-before-thermo": (lambda p: ["watch", str(banner_only(p)), "--wait", "0.5", "--poll", "0.1"],
                                        ["log.lammps has no thermo row and has not grown for 0.5 s"]),
    "watch-poll-0": (lambda p: ["watch", str(p / "log.lammps"), "--poll", "0"], ["argument --poll: 0 is outside"]),
    "sizes-a-folder": (lambda p: ["sizes", str(p)], ["argument SIZES_CSV", "is a folder"]),
}


@pytest.mark.timeout(60)
@pytest.mark.parametrize("case", list(CASES), ids=list(CASES))
def test_issue32_cases(tmp_path, capsys, case):
    argv, words = CASES[case]
    argv = argv(tmp_path)
    t0 = time.monotonic()
    code = cli(argv)
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 2 and len(err) == 1 and err[0].startswith("ERROR: "), (code, err)
    for w in words:
        assert w in err[0], (w, err[0])
    assert time.monotonic() - t0 < 15, "refused before any work"
    assert not (tmp_path / "o" / "report.md").exists() and not (tmp_path / "g" / "sizes.csv").exists()


@pytest.fixture
def cycle_run(tmp_path):
    from test_cycle_postproc import write_cycle_run
    return write_cycle_run(tmp_path / "run")


@pytest.mark.parametrize("csv,argv,words", [
    ("time_min,relative_density\n0,58.7\n10,97.55\n", [], ["line 2: relative_density 58.7 is outside (0, 1]", "percent?"]),
    ("time_min;relative_density\n0;0,587\n", [], ["line 1", "split by ';'"]),
    ("time_min,relative_density\n0,0.6\n", ["--measured-err", "-0.01"], ["argument --measured-err: -0.01 is outside"]),
    (None, ["--heating-rate", "10"], ["--heating-rate and --measured-err apply to --measured points"]),
], ids=["report-measured-percent", "report-measured-semicolons", "report-measured-err-negative", "report-rate-without-measured"])
def test_report_measured(tmp_path, capsys, cycle_run, csv, argv, words):
    """`report --measured` reads its CSV with the loop's schema: one ERROR line before any figure."""
    extra = []
    if csv is not None:
        (tmp_path / "m.csv").write_text(csv)
        extra = ["--measured", str(tmp_path / "m.csv")]
    assert cli(["report", str(cycle_run), "--out", str(tmp_path / "out"), *extra, *argv]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and err[0].startswith("ERROR: "), err
    for w in words:
        assert w in err[0], (w, err[0])
    assert not (tmp_path / "out" / "report.md").exists()


@pytest.mark.parametrize("argv,words", [
    (lambda run, csv: ["--measured", csv, "--measured", f"1={csv}"], ["run 1", "already has measured points"]),
    (lambda run, csv: ["--labels", "a", "a"], ["--labels: a given to more than one run"]),
], ids=["compare-two-csvs-for-one-run", "compare-same-label"])
def test_compare_refuses_what_it_would_drop(tmp_path, capsys, cycle_run, argv, words):
    (tmp_path / "m.csv").write_text("time_min,relative_density\n0,0.6\n10,0.7\n")
    extra = argv(cycle_run, str(tmp_path / "m.csv"))
    labels = [] if "--labels" in extra else ["--labels", "a", "b"]
    assert cli(["compare", str(cycle_run), str(cycle_run), *labels, "--out", str(tmp_path / "out"), *extra]) == 2
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert len(err) == 1 and err[0].startswith("ERROR: "), err
    for w in words:
        assert w in err[0], (w, err[0])


def test_relative_paths_are_resolved_before_the_run(tmp_path, monkeypatch):
    """A relative --liggghts (or --out) is made absolute at parse time: the runs start in their own
    folders, where the relative path would name nothing."""
    from liggghts_sinter.__main__ import _binary, _out_dir
    (tmp_path / "bin").mkdir()
    exe = tmp_path / "bin" / "liggghts"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    monkeypatch.chdir(tmp_path)
    assert _binary("bin/liggghts") == str(exe) and os.path.isabs(_out_dir("out/x"))
    exe.chmod(0o644)
    with pytest.raises(Exception, match="is not executable"):
        _binary("bin/liggghts")


@pytest.mark.timeout(120)
def test_a_fit_at_its_evaluation_cap_is_no_result(tmp_path, capsys):
    """--max-nfev 10 stops the fit before it converges: exit 1, one ERROR line, the report marked failed."""
    code = cli(loop(dataset(tmp_path), tmp_path, "--max-nfev", "10", "--max-effects", "0", "--dem-confirm", "0"))
    err = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert code == 1 and len(err) == 1 and err[0].startswith("ERROR: the final fit did not converge"), (code, err)
    assert "## The fit failed" in (tmp_path / "o" / "report.md").read_text()


def test_docs_list_every_case():
    """docs/inputs.md names every case of this file, and every case or test it names exists"""
    from test_bad_input import _doc_rows, _other_test_ids
    listed = {c for section in ("## Files the user writes", "## Values of the Python command line")
              for row in _doc_rows(section) for c in re.findall(r"`([\w-]+)`", row[-1])}
    assert set(CASES) <= listed, set(CASES) - listed
    assert listed <= set(_other_test_ids()), listed - set(_other_test_ids())


@pytest.mark.parametrize("argv", [["materials", "--help"], ["materials", "nope.toml", "--out", "x.in"], ["--help"],
                                  ["no-such-command"]])
def test_a_light_subcommand_does_not_wait_for_the_heavy_modules(argv):
    """Only the named subcommand's options are built: `materials`, `--help` and a usage error import
    neither the fitting (lmfit), the packer (scipy.spatial) nor pandas."""
    import subprocess
    import sys
    code = ("import sys; from liggghts_sinter.__main__ import main; main(sys.argv[1:]); "
            "print(sorted(m for m in ('lmfit', 'scipy.spatial', 'pandas') if m in sys.modules))")
    res = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=60, cwd=REPO)
    assert res.stdout.strip().splitlines()[-1] == "[]", (res.stdout[-300:], res.stderr[-300:])
