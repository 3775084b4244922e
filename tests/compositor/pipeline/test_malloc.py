"""keep_freed_memory: worker threads reuse the pages of freed frame buffers."""

import platform
import subprocess
import sys

import pytest

SCRIPT = """
import resource, sys, threading
import numpy as np
from compositor.pipeline.malloc import keep_freed_memory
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
