"""check_outputs: what no render or contact sheet may write over, each refusal naming the path."""

import os
import subprocess
import sys

import pytest

from bary_comp.errors import UsageError
from bary_comp.io.output_safety import check_outputs


@pytest.fixture
def inputs(tmp_path):
    folder = tmp_path / "T0"
    folder.mkdir()
    frame = folder / "t0.0001.exr"
    frame.write_bytes(b"x")
    return folder, frame


def _refused(paths, inputs, **kw):
    folder, frame = inputs
    kw.setdefault("replace", False)
    kw.setdefault("example", "c.####.exr")
    with pytest.raises(UsageError) as err:
        check_outputs([str(p) for p in paths], [str(frame)], [str(folder)], **kw)
    assert err.value.exit_code == 2
    return str(err.value)


def test_an_input_file_by_name_link_or_hard_link(tmp_path, inputs):
    _, frame = inputs
    assert "would overwrite an input file" in _refused([frame], inputs, replace=True)
    link = tmp_path / "link.exr"
    link.symlink_to(frame)
    assert "would overwrite an input file" in _refused([link], inputs, replace=True)
    hard = tmp_path / "hard.exr"
    os.link(frame, hard)
    message = _refused([hard], inputs, replace=True)
    assert "would overwrite an input file" in message and str(hard) in message


def test_inside_an_input_directory_or_a_directory(tmp_path, inputs):
    folder, _ = inputs
    message = _refused([folder / "c.0001.exr"], inputs, replace=True)
    assert "inside the input directory" in message and str(folder) in message
    (tmp_path / "out").mkdir()
    message = _refused([tmp_path / "out"], inputs, replace=True, example="sheet.png")
    assert "is a directory" in message and f"{tmp_path / 'out'}/sheet.png" in message


def test_existing_outputs_need_leave(tmp_path, inputs):
    folder, frame = inputs
    old = [tmp_path / f"c.000{i}.exr" for i in (1, 2, 3)]
    for p in old:
        p.write_bytes(b"old")
    message = _refused(old, inputs, keep_option=True)
    assert f"{old[0]} and 2 more already exist(s)" in message and "--skip-existing" in message
    assert "--skip-existing" not in _refused(old[:1], inputs)
    check_outputs([str(p) for p in old], [str(frame)], [str(folder)], replace=True, example="c.####.exr")
    check_outputs([str(tmp_path / "new.exr")], [str(frame)], [str(folder)], replace=False, example="c.####.exr")
    assert [p.read_bytes() for p in old] == [b"old"] * 3  # a check writes nothing


def test_a_dangling_link_counts_as_existing(tmp_path, inputs):
    dangling = tmp_path / "c.exr"
    dangling.symlink_to(tmp_path / "nowhere.exr")
    assert "already exist(s)" in _refused([dangling], inputs)


def test_the_render_and_the_contact_sheet_use_it(seqs):
    """Both commands refuse an output inside an input directory with the same words."""
    tmp, _ = seqs
    render = subprocess.run(
        [
            sys.executable,
            "-m",
            "bary_comp",
            str(tmp / "T0"),
            str(tmp / "T1"),
            str(tmp / "W"),
            "-o",
            str(tmp / "T0" / "c.####.png"),
        ],
        capture_output=True,
        text=True,
    )
    sheet = subprocess.run(
        [
            sys.executable,
            "-m",
            "bary_comp",
            "preview",
            str(tmp / "T0"),
            str(tmp / "T1"),
            str(tmp / "W"),
            "--frame",
            "1001",
            "-o",
            str(tmp / "T0" / "sheet.png"),
        ],
        capture_output=True,
        text=True,
    )
    for result in (render, sheet):
        assert result.returncode == 2 and "inside the input directory" in result.stderr + result.stdout
    assert sorted(os.listdir(tmp / "T0")) == [f"x.{f}.png" for f in range(1001, 1005)]
