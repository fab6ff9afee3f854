"""``cablesag cache``: where the kernels are, compiling ahead, clearing."""

from __future__ import annotations

import os
import subprocess
import sys

from cablesag._core._jit import cache_dir
from cablesag.cli.main import main


def test_info_names_this_versions_folder(capsys):
    assert main(["cache"]) == 0
    out = capsys.readouterr().out
    assert str(cache_dir()) in out and "files" in out


def test_warm_runs_every_common_call_and_fills_the_cache(capsys):
    assert main(["cache", "--warm"]) == 0
    out = capsys.readouterr().out
    for what in ("inverse kinematics, one pose", "forward statics", "prepared solvers"):
        assert what in out
    assert any(cache_dir().rglob("*.nbi"))  # numba's index files of the cached kernels


def test_clear_removes_every_versions_kernels_and_nothing_else(tmp_path):
    old = tmp_path / "numba-0123456789abcdef"
    old.mkdir()
    (old / "kernel.nbi").write_bytes(b"x")
    mine = tmp_path / "notes.txt"
    mine.write_text("kept")
    code = "import sys; from cablesag.cli.main import main; sys.exit(main(['cache', '--clear']))"
    env = {**os.environ, "CABLESAG_CACHE_DIR": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert "kernel cache folder(s) under" in out.stdout
    assert not old.exists() and mine.read_text() == "kept"
