"""keep_freed_memory: worker threads reuse the pages of freed frame buffers."""

import platform
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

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


@pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc", reason="glibc only")
def test_threads_reuse_freed_frame_buffers():
    def faults(mode):
        out = subprocess.run([sys.executable, "-c", SCRIPT, mode], capture_output=True, text=True, check=True)
        return [int(x) for x in out.stdout.split()]

    first, later = faults("on")
    assert later < first / 2, (first, later)  # ten more frames per thread, almost no new pages
    first, later = faults("off")
    assert later > 2 * first, (first, later)  # without it every frame maps fresh pages


@pytest.mark.skipif(platform.system() != "Linux" or platform.libc_ver()[0] != "glibc", reason="glibc only")
def test_an_h264_render_gives_the_same_bytes_every_run(tmp_path):
    # With freed buffers kept for reuse, libx264 read bytes an earlier frame left behind: the
    # sample's frames 9 on came out different on every run until fill_reused_memory.
    sample = [f"sample_sequences/{name}" for name in ("T0", "T1", "W")]
    outputs = []
    for run in range(3):
        out = tmp_path / f"c{run}.mp4"
        command = [sys.executable, "-m", "bary_comp", *sample, "-o", str(out), "--frames", "1001-1016", "-q"]
        subprocess.run(command, check=True, cwd=ROOT)
        outputs.append(out.read_bytes())
    assert outputs[0] == outputs[1] == outputs[2]
