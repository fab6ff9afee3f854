"""Output folders (``cablesag.output``; issue 13, item 5): atomic files, a manifest written
last, reruns that leave no stale file, bad ``--out`` paths and Ctrl-C refused cleanly."""

from __future__ import annotations

import hashlib
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cablesag import __version__
from cablesag.cli.main import main
from cablesag.output import MANIFEST, RunFolder, atomic_path, check_folder, check_output_file

UNWRITABLE = Path("/sys/cablesag-test-output")  # refused even to an administrator
needs_sys = pytest.mark.skipif(not Path("/sys").is_dir(), reason="needs Linux's /sys")


def manifest(folder: Path) -> dict:
    return json.loads((folder / MANIFEST).read_text(encoding="utf-8"))


def test_files_and_a_manifest_written_last(tmp_path):
    out = tmp_path / "new" / "run"
    with RunFolder(out, command="demo --x 1", inputs={"x": 1}) as run:
        assert manifest(out)["complete"] is False  # written first
        run.write_text("a.txt", "alpha\n")
        with run.open("b.csv", newline="") as fh:
            fh.write("x,y\n1,2\n")
        with run.file("c.bin") as tmp:
            assert tmp.parent == out and tmp.suffix == ".bin" and tmp.name.startswith(".")
            tmp.write_bytes(b"\x00\x01")
            assert not (out / "c.bin").exists()  # in place only when complete
        assert manifest(out)["complete"] is False
    data = manifest(out)
    assert data["complete"] is True and data["status"] == "complete"
    assert data["cablesag"] == __version__ and data["command"] == "demo --x 1"
    assert data["inputs"] == {"x": 1} and data["finished"] >= data["started"]
    assert [f["name"] for f in data["files"]] == ["a.txt", "b.csv", "c.bin"]
    for entry in data["files"]:
        raw = (out / entry["name"]).read_bytes()
        assert entry["bytes"] == len(raw)
        assert entry["sha256"] == hashlib.sha256(raw).hexdigest()
    assert sorted(p.name for p in out.iterdir()) == ["a.txt", "b.csv", "c.bin", MANIFEST]
    assert run.files == [out / "a.txt", out / "b.csv", out / "c.bin"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "f.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("disk full")
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["f.txt"]


@pytest.mark.parametrize(
    ("error", "status"), [(KeyboardInterrupt, "interrupted"), (RuntimeError, "failed: ")]
)
def test_an_interrupted_run_says_so_in_its_manifest(tmp_path, error, status):
    with pytest.raises(error) as info, RunFolder(tmp_path, command="demo") as run:
        run.write_text("done.txt", "1")
        with run.file("half.txt") as tmp:
            tmp.write_text("half")
            raise error()
    data = manifest(tmp_path)
    assert data["complete"] is False and data["status"].startswith(status)
    assert [f["name"] for f in data["files"]] == ["done.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["done.txt", MANIFEST]
    assert any("are incomplete" in note for note in info.value.__notes__)


def test_a_rerun_marks_the_old_manifest_and_removes_the_old_files_first(tmp_path):
    with RunFolder(tmp_path, command="first", may_write=("a.txt", "b.txt")) as run:
        run.write_text("a.txt", "1")
        run.write_text("b.txt", "2")
        run.write_text("extra.txt", "3")
    (tmp_path / "mine.txt").write_text("the user's")  # not a file of any run
    (tmp_path / ".partial-0000-a.txt").write_text("left by a killed run")
    with RunFolder(tmp_path, command="second", may_write=("a.txt", "b.txt")) as run:
        # before anything is written: the old manifest is replaced, the old files are gone
        assert manifest(tmp_path)["command"] == "second"
        assert manifest(tmp_path)["complete"] is False
        assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST, "mine.txt"]
        run.write_text("a.txt", "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.txt", MANIFEST, "mine.txt"]


def test_without_a_manifest_only_the_names_the_run_may_write_are_removed(tmp_path):
    for name in ("workspace.npz", "notes.txt"):
        (tmp_path / name).write_text("old")
    with RunFolder(tmp_path, command="x", may_write=("workspace.npz", "workspace.csv")) as run:
        run.write_text("workspace.csv", "new")
    assert sorted(p.name for p in tmp_path.iterdir()) == [MANIFEST, "notes.txt", "workspace.csv"]


def test_a_manifest_never_makes_files_elsewhere_go(tmp_path):
    outside = tmp_path / "outside.txt"
    outside.write_text("keep")
    folder = tmp_path / "run"
    folder.mkdir()
    listed = [{"name": n} for n in ("../outside.txt", str(outside), "sub/x", MANIFEST)]
    (folder / MANIFEST).write_text(json.dumps({"format": "cablesag-run", "files": listed}))
    with RunFolder(folder, command="x"):
        pass
    assert outside.read_text() == "keep"


def test_a_manifest_that_is_not_a_runs_is_refused(tmp_path):
    (tmp_path / MANIFEST).write_text('{"name": "my web app", "files": ["index.html"]}')
    (tmp_path / "index.html").write_text("the user's")
    with pytest.raises(ValueError, match=r"holds a manifest.json that is not a cablesag run's"):
        RunFolder(tmp_path, command="x").__enter__()
    assert (tmp_path / "index.html").exists()
    assert json.loads((tmp_path / MANIFEST).read_text())["name"] == "my web app"


def test_names_must_be_plain(tmp_path):
    with RunFolder(tmp_path, command="x") as run:
        for name in ("../x", "a/b", MANIFEST, ".hidden", ""):
            with pytest.raises(ValueError, match=r"file name must be a plain name"):
                run.write_text(name, "")
    with pytest.raises(ValueError, match=r"is not open"):
        run.write_text("late.txt", "")


def test_bad_folders_are_refused_naming_them(tmp_path):
    afile = tmp_path / "afile"
    afile.write_text("")
    with pytest.raises(ValueError, match=r"output folder '.*afile' is an existing file"):
        check_folder(afile)
    with pytest.raises(ValueError, match=r"cannot create the output folder '.*afile/sub/deeper': "):
        RunFolder(afile / "sub" / "deeper", command="x").__enter__()
    with pytest.raises(ValueError, match=r"'.*afile' is a file, not a folder"):
        check_output_file(afile / "fig.png")
    with pytest.raises(ValueError, match=r"is an existing folder, not a file"):
        check_output_file(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]  # nothing created


@needs_sys
def test_an_unwritable_folder_is_refused():
    with pytest.raises(ValueError, match=r"cannot write the output folder '/sys/cablesag-test"):
        check_folder(UNWRITABLE / "deeper")
    with pytest.raises(ValueError, match=r"'/sys' is not writable"):
        check_output_file(UNWRITABLE.with_suffix(".png"))


@pytest.mark.parametrize(
    "argv",
    [
        ["workspace", "--step", "2", "--no-progress", "--out"],
        ["reproduce", "--quick", "--no-progress", "--out"],
        ["show", "--plot"],
    ],
    ids=["workspace", "reproduce", "show"],
)
def test_commands_refuse_a_bad_output_path_in_one_line(capsys, tmp_path, argv):
    afile = tmp_path / "afile.png"
    afile.write_text("")
    folder = tmp_path / "folder.png"
    folder.mkdir()
    if argv[0] == "show":  # one file: refused where it cannot be a file
        cases = {"a folder": (folder, folder), "under a file": (afile / "x.png", afile)}
        unwritable = UNWRITABLE.with_suffix(".png")
    else:
        cases = {"a file": (afile, afile), "under a file": (afile / "sub", afile)}
        unwritable = UNWRITABLE
    if Path("/sys").is_dir():
        cases["unwritable"] = (unwritable, Path("/sys"))
    for what, (path, named) in cases.items():
        code = main([*argv, str(path)])
        err = capsys.readouterr().err
        assert code == 2, what
        assert err.count("\n") == 1 and err.startswith("cablesag: error: "), (what, err)
        assert f"'{named}'" in err, (what, err)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile.png", "folder.png"]


def test_workspace_rerun_leaves_no_stale_file(tmp_path, capsys):
    out = tmp_path / "ws"
    base = ["workspace", "--step", "2", "--no-progress", "--out", str(out)]
    assert main(base) == 0
    assert (out / "workspace.npz").exists() and (out / "workspace_slices.png").exists()
    assert main([*base, "--format", "csv", "--no-plots"]) == 0
    capsys.readouterr()
    names = sorted(p.name for p in out.iterdir())
    assert names == [MANIFEST, "summary.json", "summary.md", "workspace.csv"]
    data = manifest(out)
    assert data["complete"] is True
    assert data["command"].startswith("cablesag workspace --step 2")
    assert data["inputs"]["format"] == "csv" and data["inputs"]["step"] == [2.0]


def test_reproduce_rerun_replaces_every_file_of_the_earlier_run(tmp_path, capsys):
    out = tmp_path / "results"
    out.mkdir()
    # an earlier run's folder without a manifest (version 0.1), with a file of the user's
    for name in ("report.md", "trajectory.csv", "workspace.csv", "robot_sag.png"):
        (out / name).write_text("earlier run")
    (out / "my-notes.txt").write_text("the user's")
    argv = ["reproduce", "--quick", "--no-plots", "--no-workspace", "--no-progress"]
    assert main([*argv, "--out", str(out)]) == 0
    capsys.readouterr()
    data = manifest(out)
    written = {f["name"] for f in data["files"]}
    studies = {"trajectory.csv", "payload.csv", "poses.csv", "poses_table.md", "report.md"}
    calibration = {"calibration.csv", "calibration_models.csv", "calibration.md"}
    assert written == studies | calibration | {"pulleys.csv", "pulleys.md"}
    assert {p.name for p in out.iterdir()} == written | {MANIFEST, "my-notes.txt"}
    assert "earlier run" not in (out / "report.md").read_text()
    assert data["complete"] is True and data["inputs"]["robot"] == "cogiro"
    assert data["inputs"]["quick"] is True and len(data["inputs"]["robot_sha256"]) == 64


def test_ctrl_c_ends_reproduce_in_one_line_with_an_incomplete_manifest(tmp_path):
    out = tmp_path / "results"
    proc = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "cablesag",
            "reproduce",
            "--quick",
            "--no-progress",
            "--out",
            str(out),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        # a run started in the background by a shell inherits an ignored SIGINT: restore it
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:  # once the first table is written
            if (out / "trajectory.csv").exists():
                break
            assert proc.poll() is None, proc.communicate()
            time.sleep(0.05)
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert err == (
        f"cablesag: interrupted; the results in '{out}' are incomplete: its manifest.json says "
        '"complete": false\n'
    )
    data = manifest(out)
    assert data["complete"] is False and data["status"] == "interrupted"
    assert "trajectory.csv" in {f["name"] for f in data["files"]}
    assert not [p for p in out.iterdir() if p.name.startswith(".partial-")]
