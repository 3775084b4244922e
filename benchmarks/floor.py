"""The I/O floor: bary-comp's reads and writes with the same settings, but no blend.

    python benchmarks/floor.py T0/ T1/ W/ -o OUT/c.####.exr [--threads 2]
    python benchmarks/floor.py T0/ T1/ W/ -o OUT/c.####.png [--png-level 1] [--png-filter 16]
    python benchmarks/floor.py T0/ T1/ W/ -o OUT/c.mp4     [--crf 18 --preset medium]
    python benchmarks/floor.py T0/ T1a/ Wa/ T1b/ Wb/ ... -o OUT/c.####.exr   (several lights)

Per frame it reads T0, T1 and W (or every input given: a render of K lights reads 2K+1) (OIIO, converted to float32 as the blend needs them) and writes
T0's pixels back out: EXR half ZIP (all channels), PNG 8-bit RGB with bary-comp's default zlib
level 1 and SUB filter (OIIO's float -> uint8 on write; no colour transform, so an EXR -> PNG floor
has no linear -> sRGB step), or H.264 through PyAV
(libx264, crf 18, preset medium, yuv420p, BT.709 matrix). Frames run on a pool of ``--threads``
threads (OIIO releases the GIL while it decodes and encodes); for mp4 the pool reads ahead and the
main thread encodes in order.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import OpenImageIO as oiio

FRAME_RE = re.compile(r"^(?P<stem>.*?)\.?(?P<num>\d+)\.(?P<ext>[A-Za-z0-9]+)$")


def frames_of(d: Path) -> dict[int, Path]:
    out = {}
    for p in sorted(d.iterdir()):
        m = FRAME_RE.match(p.name)
        if m and p.is_file():
            out[int(m["num"])] = p
    return out


def read(path: Path) -> np.ndarray:
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise RuntimeError(f"cannot open {path}: {oiio.geterror()}")
    try:
        px = inp.read_image(0, 0, 0, inp.spec().nchannels, oiio.FLOAT)
        if px is None:
            raise RuntimeError(f"cannot read {path}: {inp.geterror()}")
    finally:
        inp.close()
    return px


def write_image(path: str, px: np.ndarray, args) -> None:
    h, w, c = px.shape
    if path.lower().endswith(".exr"):
        spec = oiio.ImageSpec(w, h, c, oiio.HALF)
        spec.attribute("compression", args.exr_compression)
    else:  # png: 8-bit RGB
        px = px[:, :, :3]
        spec = oiio.ImageSpec(w, h, 3, oiio.UINT8)
        spec.attribute("png:compressionLevel", int(args.png_level))
        spec.attribute("png:filter", int(args.png_filter))
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise RuntimeError(f"cannot write {path}: {oiio.geterror()}")
    try:
        if not out.write_image(np.ascontiguousarray(px)):
            raise RuntimeError(f"cannot write {path}: {out.geterror()}")
    finally:
        out.close()


def frame_path(pattern: str, n: int) -> str:
    return re.sub(r"#+", lambda m: f"{n:0{len(m.group(0))}d}", pattern)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("inputs", type=Path, nargs="+", help="T0 first, then the other inputs")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--threads", type=int, default=2, help="frames in flight (default 2)")
    ap.add_argument("--oiio-threads", type=int, default=None, help="OIIO's own thread count (default: OIIO's)")
    ap.add_argument("--exr-compression", default="zip")
    ap.add_argument("--png-level", type=int, default=1, help="zlib level 0-9 (default 1, as bary-comp)")
    ap.add_argument(
        "--png-filter", type=int, default=16, help="png:filter, libpng flags (default 16 = SUB, as bary-comp)"
    )
    ap.add_argument("--crf", default="18")
    ap.add_argument("--preset", default="medium")
    ap.add_argument("--fps", type=int, default=24)
    args = ap.parse_args(argv)
    if args.oiio_threads is not None:
        oiio.attribute("threads", args.oiio_threads)

    seqs = [frames_of(d) for d in args.inputs]
    nums = sorted(set.intersection(*(set(s) for s in seqs)))
    if not nums:
        print("floor: no frames in common", file=sys.stderr)
        return 2

    def load(n):
        t0, *others = (read(s[n]) for s in seqs)
        del others  # read, as the blend would; no blend
        return t0

    with ThreadPoolExecutor(max(1, args.threads)) as pool:
        if not args.output.lower().endswith(".mp4"):
            Path(args.output).parent.mkdir(parents=True, exist_ok=True)

            def one(n):
                write_image(frame_path(args.output, n), load(n), args)

            for _ in pool.map(one, nums):
                pass
            return 0
        return encode_mp4(args, nums, pool, load)


def encode_mp4(args, nums, pool, load) -> int:
    import av
    from av.video.reformatter import Colorspace

    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    container = av.open(args.output, "w")
    stream = None
    window: deque = deque()
    todo = iter(nums)

    def submit():
        n = next(todo, None)
        if n is not None:
            window.append(pool.submit(load, n))

    for _ in range(2 * max(1, args.threads)):
        submit()
    while window:
        px = window.popleft().result()
        submit()
        rgb = (np.clip(px[:, :, :3], 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
        if stream is None:
            stream = container.add_stream("libx264", rate=args.fps)
            stream.width, stream.height = rgb.shape[1], rgb.shape[0]
            stream.pix_fmt = "yuv420p"
            stream.options = {"crf": str(args.crf), "preset": args.preset}
            stream.codec_context.colorspace = Colorspace.ITU709
        frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
        frame = frame.reformat(format="yuv420p", src_colorspace=Colorspace.ITU709, dst_colorspace=Colorspace.ITU709)
        for packet in stream.encode(frame):
            container.mux(packet)
    for packet in stream.encode():
        container.mux(packet)
    container.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
