"""The build: the plugin is inside the binary, and bad set-up stops with a clear message."""
import os
import subprocess
from pathlib import Path

import pytest

from harness import REPO, liggghts_binary

TARBALL = REPO / "build" / "liggghts" / "download" / "liggghts_3.8.0+repack1.orig.tar.xz"
OUR_STYLES = ["sinter", "sinter/temperature", "sinter/press", "sinter/density"]


def test_plugin_styles_listed_by_liggghts_h():
    out = subprocess.run([str(liggghts_binary()), "-h"], capture_output=True, text=True, errors="replace",
                         timeout=60).stdout
    words = out.split()
    for style in OUR_STYLES:
        assert words.count(style) >= 1, f"{style} missing from liggghts -h"
    assert "LIGGGHTS-PUBLIC 3.8.0" in out


def configure(tmp_path, *args, env=None):
    return subprocess.run(["cmake", "-S", str(REPO), "-B", str(tmp_path / "b"), *args], capture_output=True,
                          text=True, timeout=300, env=env)


def test_wrong_checksum_stops(tmp_path):
    fake = tmp_path / "fake.tar.xz"
    fake.write_bytes(os.urandom(4096))
    res = configure(tmp_path, f"-DLIGGGHTS_SOURCE={fake}")
    assert res.returncode != 0
    assert "ERROR: checksum mismatch" in res.stderr and "expected sha256 c18721d9" in res.stderr


def test_missing_source_stops(tmp_path):
    res = configure(tmp_path, f"-DLIGGGHTS_SOURCE={tmp_path / 'nothere.tar.xz'}")
    assert res.returncode != 0 and "does not exist" in res.stderr


def test_folder_that_is_not_liggghts_stops(tmp_path):
    (tmp_path / "src").mkdir()
    res = configure(tmp_path, f"-DLIGGGHTS_SOURCE={tmp_path}")
    assert res.returncode != 0 and "not a LIGGGHTS tree" in res.stderr


def test_missing_mpi_compiler_stops(tmp_path):
    res = configure(tmp_path, "-DMPI_CXX_COMPILER=/nonexistent/mpicxx", "-DMPI_CXX_SKIP_MPICXX=ON")
    assert res.returncode != 0 and "no MPI C++ compiler found" in res.stderr


@pytest.mark.slow
@pytest.mark.skipif(not TARBALL.exists(), reason="needs the downloaded Debian tarball in build/")
def test_build_failure_shows_last_log_lines(tmp_path):
    """A plugin file that does not compile: setup.sh stops with ERROR and the compiler's message."""
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    copy = tmp_path / "repo"
    for f in files:
        dst = copy / f
        dst.parent.mkdir(parents=True, exist_ok=True)
        dst.write_bytes((REPO / f).read_bytes())
        dst.chmod((REPO / f).stat().st_mode)
    (copy / "src_plugin" / "broken_on_purpose.cpp").write_text("int f() { return not_declared_anywhere; }\n")
    env = dict(os.environ, LIGGGHTS_SINTER_SKIP_PIP="1", LIGGGHTS_CMAKE_ARGS=f"-DLIGGGHTS_SOURCE={TARBALL}")
    res = subprocess.run(["bash", str(copy / "scripts" / "setup.sh")], capture_output=True, text=True, env=env,
                         timeout=900)
    assert res.returncode != 0
    assert "ERROR: the LIGGGHTS build failed" in res.stderr
    assert "not_declared_anywhere" in res.stderr, res.stderr[-2000:]
