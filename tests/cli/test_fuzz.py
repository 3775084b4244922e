"""A reproducible fuzz of the image readers with mutated real files: a fixed number of cases
per file kind (BARY_COMP_FUZZ_CASES, default 8; set it higher for a longer run), each mutated
by its own seed ``(kind index, case)``, so a failing case replays from its test id alone
(``pytest tests/cli/test_fuzz.py -k "png16-5"``)."""

import os

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from tests.imagefiles import write_file

runner = CliRunner()
CASES = int(os.environ.get("BARY_COMP_FUZZ_CASES", "8"))
KINDS = ["exr", "exr_tiled", "png", "png16"]


@pytest.fixture(scope="module")
def good(tmp_path_factory):
    return seeds(tmp_path_factory.mktemp("fuzz_seeds"))


def seeds(tmp_path):
    rng = np.random.default_rng(0)
    files = {}
    files["exr"] = write_file(
        tmp_path / "seed.exr",
        rng.random((16, 16, 4), dtype=np.float32),
        pixel_type="half",
        attrs=[("compression", "zip")],
    ).read_bytes()
    files["exr_tiled"] = write_file(
        tmp_path / "seedt.exr",
        rng.random((16, 16, 3), dtype=np.float32),
        spec_edit=lambda s: (setattr(s, "tile_width", 8), setattr(s, "tile_height", 8)),
    ).read_bytes()
    files["png"] = write_file(tmp_path / "seed.png", rng.integers(0, 256, (16, 16, 3)).astype(np.uint8)).read_bytes()
    files["png16"] = write_file(
        tmp_path / "seed16.png", rng.integers(0, 65536, (16, 16, 4)).astype(np.uint16)
    ).read_bytes()
    return files


def mutate(data: bytes, rng) -> bytes:
    data = bytearray(data)
    kind = rng.integers(0, 4)
    if kind == 0:  # truncate
        return bytes(data[: rng.integers(0, len(data))])
    if kind == 1:  # flip bytes in the header
        for _ in range(rng.integers(1, 4)):
            data[rng.integers(0, min(len(data), 200))] ^= int(rng.integers(1, 256))
    elif kind == 2:  # flip bytes anywhere
        for _ in range(rng.integers(1, 8)):
            data[rng.integers(0, len(data))] ^= int(rng.integers(1, 256))
    else:  # splice in random bytes
        at = rng.integers(0, len(data))
        data[at:at] = rng.integers(0, 256, rng.integers(1, 64)).astype(np.uint8).tobytes()
    return bytes(data)


@pytest.mark.parametrize("case", range(CASES))
@pytest.mark.parametrize("kind", KINDS)
def test_mutated_files_end_in_a_clear_error_or_a_valid_frame(tmp_path, good, kind, case):
    ext = ".png" if kind.startswith("png") else ".exr"
    t0 = tmp_path / f"t0{ext}"
    t1 = tmp_path / f"t1{ext}"
    t0.write_bytes(good[kind])
    t1.write_bytes(good[kind])
    seed = [KINDS.index(kind), case]
    w = tmp_path / f"w{ext}"
    w.write_bytes(mutate(good[kind], np.random.default_rng(seed)))
    out = tmp_path / "out" / "c.exr"
    result = runner.invoke(render_app, [str(t0), str(t1), str(w), "-o", str(out)])
    text = f"{kind} case {case} (mutation seed {seed}):\n{result.output}"
    assert result.exit_code in (0, 1, 2), text
    assert "Traceback" not in text and "internal error" not in text, text
    if result.exit_code == 0:
        assert out.exists(), text
    else:
        assert not out.exists(), text
        assert w.name in text, text
    if out.parent.exists():
        assert not [n for n in os.listdir(out.parent) if n.startswith(".bctmp")], text
