"""Temporary files: beside their final path under the final name, removed when done, on
interruption, and when a killed run left them behind."""

import os
import subprocess
import sys

import pytest

from bary_comp.errors import RenderError
from bary_comp.io import tempfiles


def test_a_temporary_file_sits_in_a_hidden_folder_beside_its_final_path(tmp_path):
    final = tmp_path / "c.0001.dpx"
    tmp = tempfiles.temp_path_for(str(final))
    folder = os.path.dirname(tmp)
    assert os.path.basename(tmp) == "c.0001.dpx"  # DPX stores its file name: the same whatever the folder
    assert os.path.dirname(folder) == str(tmp_path)
    assert os.path.basename(folder).startswith(f".bctmp-{os.getpid()}-")
    tempfiles.done(tmp)
    assert os.listdir(tmp_path) == []


def test_remove_all_removes_every_folder_in_flight(tmp_path):
    tmps = [tempfiles.temp_path_for(str(tmp_path / f"c.{i}.exr")) for i in range(3)]
    for t in tmps:
        open(t, "wb").close()
    tempfiles.remove_all()
    assert os.listdir(tmp_path) == []


def test_remove_stale_removes_only_folders_of_runs_that_are_gone(tmp_path):
    gone = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True, check=True
    )
    dead_pid = int(gone.stdout)
    (tmp_path / f".bctmp-{dead_pid}-0").mkdir()
    (tmp_path / f".bctmp-{dead_pid}-0" / "c.exr").write_bytes(b"half")
    mine = tempfiles.temp_path_for(str(tmp_path / "c.exr"))
    live = tmp_path / f".bctmp-{os.getppid()}-0"  # the parent is alive while this runs
    live.mkdir()
    (tmp_path / ".bctmp-notes").mkdir()  # not a temporary folder's name
    assert tempfiles.remove_stale(str(tmp_path)) == [f".bctmp-{dead_pid}-0"]
    assert sorted(os.listdir(tmp_path)) == sorted([os.path.basename(os.path.dirname(mine)), live.name, ".bctmp-notes"])
    tempfiles.done(mine)


def test_write_atomic_replaces_in_one_step_and_leaves_nothing(tmp_path):
    target = tmp_path / "sheet.png"
    target.write_bytes(b"old")
    tempfiles.write_atomic(str(target), b"new")
    assert target.read_bytes() == b"new" and os.listdir(tmp_path) == ["sheet.png"]


def test_write_atomic_failure_names_the_path(tmp_path):
    target = tmp_path / "missing" / "sheet.png"
    with pytest.raises(RenderError) as err:
        tempfiles.write_atomic(str(target), b"x")
    assert err.value.path == str(target) and "writing failed" in str(err.value)
    assert os.listdir(tmp_path) == []
