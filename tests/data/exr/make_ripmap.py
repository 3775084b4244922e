"""Write ``ripmap.exr``, the rip-mapped tiled EXR that test_exr_layouts reads.

    python tests/data/exr/make_ripmap.py      # needs exrmaketiled: apt-get install openexr

OpenImageIO cannot write rip-maps, so OpenEXR's own ``exrmaketiled -r`` makes it from a scanline
EXR: 37x61 half RGB (values k/8, k in 0..15, seeded), tiles 16x24 (edge tiles are partial),
ZIP, levels resampled without filtering (``-f``) so the file stays small. CI reads the committed
file and needs no OpenEXR tools.
"""

import os
import subprocess
import tempfile

import numpy as np
import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))

pixels = (np.random.default_rng(37).integers(0, 16, size=(61, 37, 3)) / 8).astype(np.float32)
with tempfile.TemporaryDirectory() as tmp:
    source = os.path.join(tmp, "scanline.exr")
    spec = oiio.ImageSpec(37, 61, 3, oiio.HALF)
    out = oiio.ImageOutput.create(source)
    assert out.open(source, spec) and out.write_image(pixels) and out.close(), oiio.geterror()
    subprocess.run(
        [
            "exrmaketiled",
            "-r",
            "-t",
            "16",
            "24",
            "-z",
            "zip",
            "-f",
            "R",
            "-f",
            "G",
            "-f",
            "B",
            source,
            os.path.join(HERE, "ripmap.exr"),
        ],
        check=True,
    )
