"""keep_freed_memory: worker threads reuse the pages of freed frame buffers, and a video render
reads none of the bytes those buffers keep."""

import os
import platform
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
GLIBC = platform.system() == "Linux" and platform.libc_ver()[0] == "glibc"
SAMPLE = [f"sample_sequences/{name}" for name in ("T0", "T1", "W")]

SCRIPT = """
import resource, sys, threading
import numpy as np
from bary_comp.pipeline.malloc import keep_freed_memory
if sys.argv[1] == "on":
    keep_freed_memory()
def frames(n):
    for _ in range(n):
        buf = np.empty(40 << 20, np.uint8)
        buf[::4096] = 1  # touch every page
        del buf
def run(n):
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    threads = [threading.Thread(target=frames, args=(n,)) for _ in range(2)]
    [t.start() for t in threads]; [t.join() for t in threads]
    return resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
first = run(1)
print(first, run(10))
"""


@pytest.mark.skipif(not GLIBC, reason="glibc only")
def test_threads_reuse_freed_frame_buffers():
    def faults(mode):
        out = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, check=True)
        return [int(x) for x in out.stdout.split()]

    first, later = faults("on")
    assert later < first / 2, (first, later)  # ten more frames per thread, almost no new pages
    first, later = faults("off")
    assert later > 2 * first, (first, later)  # without it every frame maps fresh pages


def _perturb(fill_byte: int) -> str:
    """GLIBC_TUNABLES with glibc's M_PERTURB: every block malloc hands out is filled with
    fill_byte ^ 0xFF (and every freed block with fill_byte) instead of what it held."""
    return ":".join(filter(None, [os.environ.get("GLIBC_TUNABLES"), f"glibc.malloc.perturb={fill_byte}"]))


def _render_sample(out: Path, fill_byte: int | None = None) -> bytes:
    env = dict(os.environ)
    if fill_byte is not None:
        env["GLIBC_TUNABLES"] = _perturb(fill_byte)
    command = [sys.executable, "-m", "bary_comp", *SAMPLE, "-o", str(out), "--frames", "1001-1016", "-q"]
    subprocess.run(command, check=True, cwd=ROOT, env=env)
    return out.read_bytes()


@pytest.mark.skipif(not GLIBC, reason="glibc only")
def test_an_h264_render_gives_the_same_bytes_every_run(tmp_path):
    # Freed buffers are kept for reuse (keep_freed_memory), so a byte read before it was written
    # would hold whatever an earlier frame left there, which changes with the threads' order.
    outputs = [_render_sample(tmp_path / f"c{run}.mp4") for run in range(3)]
    assert outputs[0] == outputs[1] == outputs[2]


@pytest.mark.skipif(not GLIBC, reason="glibc only")
def test_no_byte_malloc_hands_out_unwritten_reaches_an_h264_render(tmp_path):
    # Stronger than repeated runs, which agree whenever the threads happen to run in the same
    # order: with every block malloc hands out filled with another byte, any byte the pipeline,
    # PyAV, libavcodec or libx264 reads without writing it first (frame padding, line sizes,
    # the encoder's own buffers) changes the file. glibc then needs no process-wide M_PERTURB.
    probe = "import numpy as np; print(int(np.empty(1 << 16, np.uint8)[0]))"
    filled = subprocess.run(
        [sys.executable, "-c", probe],
        env={**os.environ, "GLIBC_TUNABLES": _perturb(90)},
        capture_output=True,
        text=True,
        check=True,
    )
    assert int(filled.stdout) == 90 ^ 0xFF, "glibc ignored GLIBC_TUNABLES: this test would prove nothing"
    plain = _render_sample(tmp_path / "plain.mp4")
    assert _render_sample(tmp_path / "fill5a.mp4", 0x5A) == plain
    assert _render_sample(tmp_path / "filla5.mp4", 0xA5) == plain
