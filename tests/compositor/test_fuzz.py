"""A short randomised fuzz of the image readers with mutated real files, bounded in time
(BARY_COMP_FUZZ_SECONDS, default 3; set it higher for a longer run)."""

import os
import time

import numpy as np
import pytest
from typer.testing import CliRunner

from compositor.cli import render_app
from tests.imagefiles import write_file

runner = CliRunner()
SECONDS = float(os.environ.get("BARY_COMP_FUZZ_SECONDS", "3"))


def seeds(tmp_path):
    rng = np.random.default_rng(0)
    files = {}
    files["exr"] = write_file(tmp_path / "seed.exr", rng.random((16, 16, 4), dtype=np.float32), pixel_type="half",
                              attrs=[("compression", "zip")]).read_bytes()
    files["exr_tiled"] = write_file(tmp_path / "seedt.exr", rng.random((16, 16, 3), dtype=np.float32),
                                    spec_edit=lambda s: (setattr(s, "tile_width", 8), setattr(s, "tile_height", 8))).read_bytes()
    files["png"] = write_file(tmp_path / "seed.png", rng.integers(0, 256, (16, 16, 3)).astype(np.uint8)).read_bytes()
    files["png16"] = write_file(tmp_path / "seed16.png", rng.integers(0, 65536, (16, 16, 4)).astype(np.uint16)).read_bytes()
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


@pytest.mark.parametrize("kind", ["exr", "exr_tiled", "png", "png16"])
def test_mutated_files_end_in_a_clear_error_or_a_valid_frame(tmp_path, kind):
    good = seeds(tmp_path)
    ext = ".png" if kind.startswith("png") else ".exr"
    t0 = tmp_path / f"t0{ext}"
    t1 = tmp_path / f"t1{ext}"
    t0.write_bytes(good[kind])
    t1.write_bytes(good[kind])
    rng = np.random.default_rng(abs(hash(kind)) % 2**32)
    deadline = time.time() + SECONDS / 4
    tried = 0
    while time.time() < deadline or tried < 5:
        w = tmp_path / f"w{tried}{ext}"
        w.write_bytes(mutate(good[kind], rng))
        out = tmp_path / "out" / f"c{tried}.exr"
        result = runner.invoke(render_app, [str(t0), str(t1), str(w), "-o", str(out)])
        text = result.output
        assert result.exit_code in (0, 1, 2), text
        assert "Traceback" not in text and "internal error" not in text, text
        if result.exit_code == 0:
            assert out.exists()
        else:
            assert not out.exists()
            assert w.name in text, text
        assert not [n for n in os.listdir(out.parent) if n.startswith(".bctmp")] if out.parent.exists() else True
        tried += 1
