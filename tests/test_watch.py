"""Live progress of a cycle run (liggghts_sinter.watch, CLI ``watch``): a log that grows while a
thread writes it, a finished log, a terminal, and a run that dies."""
import io
import re
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from liggghts_sinter.__main__ import main as cli
from liggghts_sinter.watch import ProgressRate, ThermoState, status_line, watch
from test_cycle_postproc import write_cycle_run

# the header as LIGGGHTS prints in.cycle's thermo_style (variables without v_), as in a real log
HEADER = ("    Step          stage           time            T_C          p_set           p_zz        rho_rel"
          "       rho_theo       rho_lens             Lz           n_11           n_12           n_22"
          "          eq_11          eq_12          eq_22          ke_el       progress        CPULeft ")


def row(step, stage, T, rho, progress, cpu_left):
    return (f"{step:8d} {stage:14d} {step * 0.005:14.8g} {T:14.8g} 30000000 29912345 {rho:14.8g} 5522.4245 "
            f"{rho:14.8g} 3.1e-05 120 210 80 0 0 0 0.0012 {progress:14.8g} {cpu_left:14.8g} ")


class Tty(io.StringIO):
    def isatty(self):
        return True


def grow(path, pause=0.05):
    """Write a cycle log the way LIGGGHTS 3.8 does: header, rows of three stages (progress 0 -> 1),
    each block closed by a 'Loop time' line with its finish time; no 'Total wall time' line."""
    with open(path, "w") as f:
        f.write("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)\n")
        f.write("Setting up run at Wed Dec 16 10:01:12 2026\n\n")
        step = 0
        for stage, T0, T1 in ((1, 20, 20), (2, 20, 1100), (3, 1100, 1100)):
            f.write(HEADER + "\n")
            for k in range(6):
                step += 1000
                p = step / 18000
                f.write(row(step, stage, T0 + (T1 - T0) * k / 5, 0.6 + 0.3 * p, p, 60 - 10 * k))
                f.flush()
                time.sleep(pause)
                f.write("\n")          # the newline after a pause: the watcher must not read half a row
                f.flush()
            f.write(f"Loop time of 1.0 on 1 procs for 6000 steps with 495 atoms, "
                    f"finish time Wed Dec 16 10:0{stage}:17 2026\n\n")
            f.flush()


def test_watch_follows_a_growing_log_until_the_run_ends(tmp_path):
    log = tmp_path / "log.lammps"
    writer = threading.Thread(target=grow, args=(log,))
    writer.start()
    out = io.StringIO()
    t0 = time.monotonic()
    code = watch(log, interval=0.0, poll=0.02, out=out)
    took = time.monotonic() - t0
    writer.join()
    assert code == 0
    assert took < 30
    lines = out.getvalue().splitlines()
    assert len(lines) >= 5, lines                       # it followed the growth, not only the end
    progress = [float(re.search(r"(\d+\.\d) %", l).group(1)) for l in lines]
    assert progress == sorted(progress) and progress[-1] == 100.0
    stages = [re.search(r"stage (\d) (\w+)", l).groups() for l in lines]
    assert ("1", "compaction") in stages and stages[-1] == ("3", "hold")
    assert "T 1100 °C" in lines[-1] and "ρ_rel 0.9000" in lines[-1]
    assert "elapsed 0:02:05" in lines[-1] and "ETA 0:00:00" in lines[-1]      # first start to last finish
    # every printed row is a complete one: no value of a half-written row
    assert all(re.search(r"ρ_rel 0\.\d{4} ", l) for l in lines)


def test_watch_of_a_finished_log_prints_one_line_and_ends(tmp_path, capsys):
    run = write_cycle_run(tmp_path / "run")
    assert cli(["watch", str(run / "log.lammps"), "--poll", "0.01"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 1
    # the last row of the hand-built log: step 5000, stage 5, T 20, rho 0.99, progress 1
    assert lines[0].startswith("stage 5 unloading | T 20 °C | ρ_rel 0.9900 | [") and "100.0 %" in lines[0]
    assert "elapsed 0:00:09" in lines[0]


def test_watch_on_a_terminal_rewrites_one_line(tmp_path):
    log = tmp_path / "log.lammps"
    writer = threading.Thread(target=grow, args=(log, 0.03))
    writer.start()
    out = Tty()
    assert watch(log, poll=0.01, out=out) == 0
    writer.join()
    text = out.getvalue()
    assert text.count("\n") == 1 and text.endswith("\n")        # one line, ended once at the end
    assert text.count("\r") >= 5
    assert "stage 3 hold" in text.rsplit("\r", 1)[1]


def test_watch_of_a_process_that_dies_without_finishing(tmp_path, capsys):
    log = tmp_path / "log.lammps"
    log.write_text(HEADER + "\n" + row(1000, 2, 500, 0.7, 0.3, 100) + "\n")
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(0.3)"])
    code = watch(log, pid=proc.pid, interval=0.0, poll=0.05)
    proc.wait()
    assert code == 1
    out, err = capsys.readouterr()
    assert "stage 2 heating" in out.splitlines()[-1]
    assert err.startswith("ERROR:") and "before the cycle was done (progress 30.0 %" in err


def test_watch_stops_at_an_error_line(tmp_path, capsys):
    log = tmp_path / "log.lammps"
    log.write_text(HEADER + "\n" + row(1000, 2, 700, 0.7, 0.3, 100) + "\n"
                   + "ERROR: fix sinter/press: particle 12 touches two periodic images of particle 40\n")
    assert watch(log, interval=0.0, poll=0.01) == 1
    err = capsys.readouterr().err
    assert err.startswith("ERROR: the run stopped: ERROR: fix sinter/press") and err.count("\n") == 1


def test_watch_without_a_log(tmp_path, capsys):
    assert cli(["watch", str(tmp_path / "nope.lammps"), "--wait", "0.1", "--poll", "0.02"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("ERROR:") and "nope.lammps" in err


def test_state_eta_and_line():
    s = ThermoState()
    s.feed("  Step v_stage v_T_C v_rho_rel v_progress CPULeft")
    assert not s.feed("WARNING: something 1 2")
    assert s.feed("100 2 650.5 0.71 0.25 90")
    assert s.values == {"step": 100, "stage": 2, "T_C": 650.5, "rho_rel": 0.71, "progress": 0.25, "cpu_left": 90}
    s.feed("Loop time of 3 on 2 procs for 100 steps with 10 atoms")
    assert not s.feed("100 2 650.5 0.71 0.25 90")            # outside a block: not a row
    r = ProgressRate(window=100)
    r.add(0, 0.1)
    assert r.eta() is None
    r.add(10, 0.2)                                           # 0.01 per s: 0.8 left -> 80 s
    assert r.eta() == pytest.approx(80)
    for t in range(20, 300, 10):                             # then faster: the window forgets the start
        r.add(t, 0.2 + 0.002 * (t - 10))
    assert r.eta() == pytest.approx((1 - (0.2 + 0.002 * 280)) / 0.002)
    line = status_line(s.values, 3725, 61, bar=False)
    assert line == ("stage 2 heating | T 650 °C | ρ_rel 0.7100 |  25.0 % | elapsed 1:02:05 | ETA 0:01:01 | "
                    "stage CPU left 0:01:30")


def test_eta_from_the_cost_per_step():
    """With in.cycle's stepleft: ETA = steps left x the wall time per step over the window,
    whatever the progress column says."""
    s = ThermoState()
    s.feed("  Step v_stage v_rho_rel v_progress stepleft CPULeft")
    assert s.feed("1000 2 0.75 0.1 9000 5")
    assert s.values["stepleft"] == 9000 and s.values["step"] == 1000
    r = ProgressRate(window=100)
    r.add(0, 0.1, 1000, 9000)
    assert r.eta() is None
    r.add(20, 0.11, 1500, 8500)                 # 500 steps in 20 s: 0.04 s per step, 8500 left
    assert r.eta() == pytest.approx(8500 * 0.04)
    r.add(40, 0.50, 1500, 8500)                 # no step in 20 s: the cost is not measurable, no ETA
    r = ProgressRate(window=100)
    r.add(0, 0.1, 1000, 9000)
    r.add(40, 0.50, 1000, 9000)
    assert r.eta() is None


def test_eta_counts_the_contacts_still_to_come():
    """A step costs in proportion to the contacts: until the end of the hold the steps left are
    priced at CONTACT_GROWTH x the contacts after the loading; after the hold at the contacts now.
    Hand values: window mean 1100 contacts, 2000 expected, 0.04 s per step."""
    r = ProgressRate(window=100)
    r.add(0, 0.1, 1000, 9000, contacts=1000, stage=2)          # the first row after the loading
    r.add(20, 0.11, 1500, 8500, contacts=1200, stage=2)
    assert r.eta() == pytest.approx(8500 * 0.04 * 2000 / 1100)
    r = ProgressRate(window=100)
    r.add(0, 0.8, 1000, 9000, contacts=2100, stage=4)           # cooling: no growth is expected
    r.add(20, 0.81, 1500, 8500, contacts=2100, stage=4)
    assert r.eta() == pytest.approx(8500 * 0.04)
    r = ProgressRate(window=100)
    r.add(0, 0.01, 0, 9000, contacts=0, stage=1)                # the loading from a packing without contacts
    r.add(20, 0.02, 500, 8500, contacts=400, stage=1)
    assert r.eta() == pytest.approx(8500 * 0.04 * 800 / 200)


def test_eta_within_a_quarter_on_a_run_whose_contacts_double():
    """A run made here: 20 000 loading steps, then heating and hold in which the contacts rise from
    N0 to 2.1 N0 (fast at first, as sintering starts), then 40 000 cold steps; a step costs
    2e-7 s x (500 + contacts). From 10 % of the wall time on the ETA is within 25 % of the time left;
    the cost per step of the window alone is not."""
    n0, hot, cold = 9000.0, 150_000, 40_000
    steps = np.arange(0, 20_000 + hot + cold + 1, 500)
    frac = np.clip((steps - 20_000) / hot, 0, 1)
    contacts = np.where(steps < 20_000, n0 * steps / 20_000, n0 * (1 + 1.1 * (1 - np.exp(-4 * frac))))
    stage = np.where(steps < 20_000, 1, np.where(steps < 20_000 + hot, 2, 4))
    cost = 2e-7 * (500 + contacts)
    wall = np.concatenate([[0.0], np.cumsum(cost[1:] * np.diff(steps))])
    new = ProgressRate(window=120)
    for t, k, c, st in zip(wall, steps, contacts, stage):
        left = steps[-1] - k
        new.add(t, k / steps[-1], k, left, contacts=c, stage=st)
        if t >= 0.1 * wall[-1] and left > 0:
            assert abs(new.eta() / (wall[-1] - t) - 1) <= 0.25, (t, new.eta(), wall[-1] - t)
    early = [t for t in wall if 0.1 * wall[-1] <= t <= 0.2 * wall[-1]]
    assert early
    old = ProgressRate(window=120)
    worst = 0.0
    for t, k in zip(wall, steps):
        old.add(t, k / steps[-1], k, steps[-1] - k)
        if t in early:
            worst = max(worst, abs(old.eta() / (wall[-1] - t) - 1))
    assert worst > 0.25, "the window's cost per step alone misses early in this run"


def test_watch_with_pid_ends_when_the_process_ends(tmp_path):
    """With --pid the watch waits for the process (in.cycle still writes after the last stage)."""
    log = tmp_path / "log.lammps"
    proc = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(1.5)"])
    writer = threading.Thread(target=grow, args=(log, 0.01))
    writer.start()
    out = io.StringIO()
    assert watch(log, pid=proc.pid, interval=0.0, poll=0.02, out=out) == 0
    assert proc.poll() is not None                           # it did not stop before the process
    writer.join()
    assert "100.0 %" in out.getvalue().splitlines()[-1]


def test_a_cycle_that_ends_just_short_of_progress_1_is_done(tmp_path):
    """The default run's last thermo row says progress 0.999998 (the last step lands within a step
    of the program's end): in.cycle's own 'cycle finished' line ends it, exit 0, no ERROR."""
    log = tmp_path / "log.lammps"
    log.write_text("LIGGGHTS (Version LIGGGHTS-PUBLIC 3.8.0)\nSetting up run at Wed Dec 16 10:01:12 2026\n\n"
                   + HEADER + "\n" + row(1000, 5, 20, 1.01, 0.5, 10) + "\n" + row(2000, 5, 20, 1.01, 0.999998, 0) + "\n"
                   + "Loop time of 1.0 on 1 procs for 2000 steps with 495 atoms, finish time Wed Dec 16 10:05:17 2026\n"
                   + "cycle finished: rho_rel 1.01 (Eq. 15), p_zz 7e4 Pa, T 20 degC\n")
    code = watch(log, pid=2 ** 22 + 12345, interval=0.0, poll=0.01, out=io.StringIO())
    assert code == 0
