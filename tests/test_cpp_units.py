"""The C++ unit tests of the plugin's LIGGGHTS-free headers (tests/cpp: the law, the contact's life,
the pair constants, the piecewise program, the density measure, the census geometry, the packer): built with
CMake without LIGGGHTS into BUILD/unit and run, one pytest case per test program."""
from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

from harness import REPO

SOURCES = REPO / "tests" / "cpp"
BUILD = Path(os.environ.get("LIGGGHTS_SINTER_BUILD", REPO / "build")) / "unit"
PROGRAMS = sorted(p.stem for p in SOURCES.glob("test_*.cpp"))


@pytest.fixture(scope="module")
def built() -> Path:
    if not shutil.which("cmake"):
        pytest.fail("cmake not found: run ./run-tests.sh (it installs the build tools)")
    for cmd in (["cmake", "-S", str(SOURCES), "-B", str(BUILD)], ["cmake", "--build", str(BUILD), "-j", "2"]):
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, f"{' '.join(cmd)} failed:\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    return BUILD


def test_every_header_test_is_found():
    assert {"test_sinter_law", "test_sinter_contact", "test_pair_constants", "test_piecewise_program",
            "test_density_measure", "test_contact_census", "test_force_biased_packing"} <= set(PROGRAMS)


@pytest.mark.parametrize("program", PROGRAMS)
def test_cpp_unit(built, program):
    proc = subprocess.run([str(built / program)], capture_output=True, text=True, timeout=120)
    summary = proc.stdout.strip().splitlines()[-1] if proc.stdout.strip() else ""
    assert proc.returncode == 0, proc.stdout[-6000:] + proc.stderr[-2000:]
    assert summary.startswith(f"{program}: ") and " 0 failed" in summary and not summary.startswith(f"{program}: 0 passed")
