"""Running the built `liggghts` from tests: write an input script into a folder, run it
(1 or more MPI ranks) with a timeout, and read its log and dumps back through postproc."""
from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

import liggghts_sinter
from liggghts_sinter import materials as material_tables

REPO = Path(__file__).resolve().parents[1]
MATERIALS = REPO / "examples" / "materials"
MEASURED = REPO / "examples" / "measured"    # the bundled measured curves (each folder with its README)
# where the tests write the LIGGGHTS includes generated from the tables (conftest.py sets a
# session temporary folder)
INCLUDE_DIR: Path | None = None


def liggghts_binary() -> Path:
    path = Path(os.environ.get("LIGGGHTS_BIN", REPO / "build" / "bin" / "liggghts"))
    if not path.exists():
        raise FileNotFoundError(f"liggghts binary not found at {path}: run ./run-tests.sh (it builds first)")
    return path


def mpi_env() -> dict:
    env = dict(os.environ)
    # Open MPI refuses root unless told; these are harmless when not root.
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_rmaps_base_oversubscribe", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    # `python -m liggghts_sinter` in a subprocess: this repository's package, whatever pip installed
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(REPO / "postproc" / "src"), env.get("PYTHONPATH")]))
    return env


@dataclass
class Run:
    folder: Path
    returncode: int
    stdout: str
    log_path: Path
    thermo: list = field(default_factory=list)

    def tail(self, n: int = 25) -> str:
        text = self.log_path.read_text(errors="replace") if self.log_path.exists() else self.stdout
        return "\n".join(text.splitlines()[-n:])

    def error_lines(self) -> list[str]:
        return [line for line in self.stdout.splitlines() if line.startswith("ERROR")]


class LiggghtsFailed(AssertionError):
    pass


def run_liggghts(script: str, folder: Path, nprocs: int = 1, variables: dict | None = None,
                 timeout: float = 600, expect_fail: bool = False) -> Run:
    """Write `script` to folder/in.test and run it. Raises LiggghtsFailed with the log's last
    lines unless the run ends as expected (exit 0, or with expect_fail an ERROR)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "in.test").write_text(script)
    cmd = [str(liggghts_binary()), "-in", "in.test", "-log", "log.liggghts", "-echo", "none"]
    for k, v in (variables or {}).items():
        cmd += ["-var", str(k), str(v)]
    if nprocs > 1:
        cmd = [shutil.which("mpirun") or "mpirun", "-np", str(nprocs)] + cmd
    try:
        proc = subprocess.run(cmd, cwd=folder, env=mpi_env(), capture_output=True, text=True,
                              errors="replace", timeout=timeout)
    except subprocess.TimeoutExpired as exc:
        out = exc.stdout.decode(errors="replace") if isinstance(exc.stdout, bytes) else (exc.stdout or "")
        raise LiggghtsFailed(f"liggghts timed out after {timeout} s in {folder}; last output:\n"
                             + "\n".join(out.splitlines()[-25:])) from None
    run = Run(folder, proc.returncode, proc.stdout + proc.stderr, folder / "log.liggghts")
    failed = proc.returncode != 0 or any(line.startswith("ERROR") for line in run.stdout.splitlines())
    if expect_fail:
        if not failed:
            raise LiggghtsFailed(f"liggghts was expected to fail but did not; last lines:\n{run.tail()}")
        return run
    if failed:
        raise LiggghtsFailed(f"liggghts failed (exit {proc.returncode}) in {folder}; last lines:\n{run.tail()}")
    run.thermo = liggghts_sinter.read_log(run.log_path)
    check_sound(run)
    return run


ATOM_EVENTS = re.compile(r"^(?:Loop time of \S+ on \d+ procs for \d+ steps with (?P<loop>\d+) atoms"
                         r"|Deleted (?P<deleted>\d+) atoms|(?:Created |  )(?P<added>\d+) atoms$)", re.M)


def cycle_rows(out: Path):
    """The thermo rows of a cycle run folder's log (the stages' blocks), one per step (a stage's
    last step is printed again at the next run's setup: the later row), indexed by Step."""
    import pandas as pd
    blocks = [b for b in liggghts_sinter.read_log(out / "log.lammps") if "time" in b]
    return pd.concat(blocks, ignore_index=True).drop_duplicates("Step", keep="last").set_index("Step")


def unique_pairs(contacts):
    """A contacts dump frame with each pair once (a pair on two ranks is in it twice), indexed by
    (smaller id, larger id)."""
    c = contacts.assign(i=contacts[["id1", "id2"]].min(axis=1), j=contacts[["id1", "id2"]].max(axis=1))
    return c.drop_duplicates(["i", "j"]).set_index(["i", "j"])


def check_finite_thermo(blocks: list, where) -> None:
    """no NaN or inf in any thermo block of a log"""
    for k, block in enumerate(blocks):
        values = block.select_dtypes("number").to_numpy(dtype=float)
        if not np.isfinite(values).all():
            bad = block.columns[~np.isfinite(values).all(axis=0)].tolist()
            raise LiggghtsFailed(f"non-finite thermo values in run {k + 1} ({', '.join(bad)}) in {where}")


def check_sound(run: Run) -> None:
    """Every successful run: no NaN or inf in its thermo output, and no particle lost (the atom
    count of the `Loop time` lines never falls; LIGGGHTS ignores lost atoms by default)."""
    check_finite_thermo(run.thermo, run.folder)
    # in output order: atoms read or created add, deleted subtract; a run ends with at least as many
    expected = 0
    for m in ATOM_EVENTS.finditer(run.stdout):
        if m["loop"]:
            if int(m["loop"]) < expected:
                raise LiggghtsFailed(f"particles lost in {run.folder}: {expected} -> {m['loop']} atoms")
            expected = int(m["loop"])
        elif m["deleted"]:
            expected -= int(m["deleted"])
        else:
            expected += int(m["added"])


# --- common input snippets --------------------------------------------------------------------

def preamble(boundary: str = "p p p") -> str:
    """The settings every input of this plugin needs (README: Running your own scripts)."""
    return f"""atom_style granular
atom_modify map array
boundary {boundary}
newton off
communicate single vel yes
units si
"""


def header(box: float = 1e-5, boundary: str = "f f f", skin: float = 5e-7, ntypes: int = 3) -> str:
    # processors * 1 1: with 2 ranks the domain splits at x = 0
    return f"""processors * 1 1
{preamble(boundary)}region box block -{box} {box} -{box} {box} -{box} {box} units box
create_box {ntypes} box
neighbor {skin} bin
neigh_modify delay 0
"""


def material_table(name: str = "nial_al2o3") -> material_tables.MaterialTable:
    """examples/materials/NAME.toml, loaded and validated."""
    return material_tables.load(MATERIALS / f"{name}.toml")


def material_include(name: str = "nial_al2o3") -> Path:
    """The LIGGGHTS include generated from examples/materials/NAME.toml (written once per session)."""
    if INCLUDE_DIR is None:
        raise RuntimeError("harness.INCLUDE_DIR is not set (tests/conftest.py sets it per session)")
    path = INCLUDE_DIR / f"{name}.in"
    if not path.exists():
        material_tables.write_include(MATERIALS / f"{name}.toml", path)
    return path


def materials(name: str = "nial_al2o3") -> str:
    return f"include {material_include(name)}\n"


def patch(text: str, old: str, new: str) -> str:
    """text with every `old` replaced by `new`; a patch that matches nothing is a broken test
    (the script it was written for changed), so it stops the test instead of running the unpatched text."""
    if old not in text:
        raise AssertionError(f"script patch matches nothing: {old!r} is not in the text")
    return text.replace(old, new)


def precise_cycle(folder: Path) -> Path:
    """in.cycle with every thermo and dump number at full precision and the box lengths in the
    thermo output, for the comparisons of the tests (the process is unchanged)."""
    from liggghts_sinter.contact_layout import local_columns
    contact_columns = local_columns(force=True)      # the cycle's contacts dump: ids, force, history
    text = (REPO / "examples" / "hot_press" / "in.cycle").read_text()
    assert text.count("c_cpgl[") == len(contact_columns), "in.cycle's contacts dump is not ids, force, history"
    precise = ('thermo_modify format float %.16g\n'
               'dump_modify particles format "%d %d' + ' %.17g' * 16 + '"\n'
               'dump_modify contacts format "' + ' '.join(['%.17g'] * len(contact_columns)) + '"\n')
    text = patch(text, "dump_modify particles every v_next_dump append yes\n",
                 "dump_modify particles every v_next_dump append yes\n" + precise)
    text = patch(text, "thermo_style custom step v_stage v_time", "thermo_style custom step lx ly v_stage v_time")
    path = folder / "in.cycle"
    path.write_text(text)
    return path


def after_loading(specimen: Path, folder: Path, **variables):
    """The last thermo row of stage 1 of in.cycle, run alone (the script cut after the stage's
    restart; the cut must match) on SPECIMEN/dense.data with extra -var pairs."""
    text = (REPO / "examples" / "hot_press" / "in.cycle").read_text()
    cut = "write_restart ${out}/stage_1.restart\n"
    assert text.count(cut) == 1, "in.cycle has no single end of stage 1 to cut at"
    folder.mkdir(parents=True)
    script = folder / "in.stage1"
    script.write_text(text[: text.index(cut) + len(cut)])
    out = folder / "run"
    cmd = [str(liggghts_binary()), "-in", str(script), "-var", "specimen", str(specimen / "dense.data"),
           "-var", "out", str(out), "-var", "matfile", str(material_include()), "-log", "none", "-echo", "none"]
    for k, v in variables.items():
        cmd += ["-var", k, str(v)]
    proc = subprocess.run(cmd, cwd=folder, env=mpi_env(), capture_output=True, text=True, errors="replace",
                          timeout=1200)
    assert proc.returncode == 0 and "ERROR" not in proc.stdout, proc.stdout[-2000:]
    return [b for b in liggghts_sinter.read_log(out / "log.lammps") if "rho_rel" in b][-1].iloc[-1]


# The tests' reduced cycle (tests/test_cycle.py, tests/test_reduced_specimen.py): 1100 degC for 5 min,
# default heating/cooling 20 degC/min, 30 MPa, on the 495-particle specimen (scale 0.1, seed 4), in.cycle's
# default path (the adaptive time scale, A70: ~96 000 steps). One periodic restart, written in the
# hold (stage 3: steps ~61 900-72 700 on 1 rank, measured), not at a stage end, on a multiple of the
# stages' 10 000-step chunks (where the uninterrupted run also asks for its next output steps).
REDUCED_PROCESS = {"Ts": 1100, "ts": 5, "p": 30}
REDUCED_RESTART_EVERY = 70000
REDUCED_RESUME_STEP = 70000
