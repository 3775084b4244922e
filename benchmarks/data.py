"""Deterministic test sequences for the benchmarks.

Three sequences (T0, T1, W) are drawn as display-referred (sRGB-encoded) RGB in [0, 1] and stored in
four encodings:

    exr       OpenEXR, half, ZIP, RGBA (RGB decoded to scene-linear, alpha = 1), scanlines
    exrtiled  the same pixels in 64x64 tiles (one level), as Arnold or RenderMan write them
    png       PNG 8-bit RGB (the display values)
    png16     PNG 16-bit RGB (the display values)

Layout (frames numbered from 1001, 4 digits)::

    <root>/seq-<W>x<H>-<N>f-s<seed>/<fmt>/T0/t0.1001.<ext>
                                         /T1/t1.1001.<ext>
                                         /W/w.1001.<ext>

A format directory is only used once it holds a ``.complete`` marker, so an interrupted run
regenerates it. Content: gradients, moving soft discs / bars, sine-wave weights and per-frame grain,
all vectorised numpy, seeded from ``(seed, sequence, frame)`` only.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

FIRST_FRAME = 1001
FORMATS = ("exr", "png", "png16", "exrtiled")
EXT = {"exr": "exr", "png": "png", "png16": "png", "exrtiled": "exr"}
TILE = 64  # exrtiled's tile width and height
SEQUENCES = ("T0", "T1", "W")
DEFAULT_ROOT = Path(__file__).resolve().parent / ".data"


@dataclass(frozen=True)
class SeqSet:
    """Where one format of one (size, length, seed) set lives."""

    root: Path  # <root>/seq-.../<fmt>
    fmt: str
    frames: int
    width: int
    height: int

    @property
    def ext(self) -> str:
        return EXT[self.fmt]

    def dir(self, seq: str) -> Path:
        return self.root / seq

    def path(self, seq: str, frame: int) -> Path:
        return self.dir(seq) / f"{seq.lower()}.{frame:04d}.{self.ext}"

    def printf(self, seq: str) -> str:
        """ffmpeg-style pattern, e.g. ``.../T0/t0.%04d.exr``."""
        return str(self.dir(seq) / f"{seq.lower()}.%04d.{self.ext}")

    def hashes(self, seq: str) -> str:
        """oiiotool-style pattern, e.g. ``.../T0/t0.#.exr`` (``#`` = 4 digits)."""
        return str(self.dir(seq) / f"{seq.lower()}.#.{self.ext}")

    @property
    def frame_range(self) -> tuple[int, int]:
        return FIRST_FRAME, FIRST_FRAME + self.frames - 1

    def files(self) -> list[Path]:
        return [self.path(s, f) for s in SEQUENCES for f in range(FIRST_FRAME, FIRST_FRAME + self.frames)]


# --------------------------------------------------------------------------------------------
# content


def _grid(width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    x = (np.arange(width, dtype=np.float32) + 0.5) / width
    y = (np.arange(height, dtype=np.float32) + 0.5) / height
    return x[None, :, None], y[:, None, None]  # broadcastable to H x W x 1


def _disc(x, y, cx, cy, r, soft, aspect):
    d = np.sqrt(((x - cx) * aspect) ** 2 + (y - cy) ** 2)
    return np.clip((r - d) / soft + 0.5, 0.0, 1.0)


def display_frame(seq: str, frame: int, width: int, height: int, seed: int = 0) -> np.ndarray:
    """One frame of a sequence: float32 ``H x W x 3`` display values in [0, 1]."""
    x, y = _grid(width, height)
    aspect = np.float32(width / height)
    t = np.float32(frame - FIRST_FRAME)
    ch = np.arange(3, dtype=np.float32)[None, None, :]
    two_pi = np.float32(2 * np.pi)
    rng = np.random.default_rng([seed, SEQUENCES.index(seq), frame])
    if seq == "T0":
        # diagonal colour gradient, slow wave, a moving warm disc
        img = 0.15 + 0.6 * (x * (1 - ch / 2) + y * (ch / 2)) + 0.1 * np.sin(two_pi * (x + y + t / 48 + ch / 3))
        m = _disc(x, y, 0.2 + 0.6 * ((t / 47) % 1), 0.5 + 0.25 * np.sin(t / 8), 0.15, 0.01, aspect)
        img = img * (1 - m) + np.array([0.9, 0.35, 0.1], np.float32) * m
        sigma = 0.03
    elif seq == "T1":
        # radial gradient, moving vertical bars, a cool disc going the other way
        r = np.sqrt(((x - 0.5) * aspect) ** 2 + (y - 0.5) ** 2)
        img = 0.85 - 0.7 * r * (1 + ch / 4)
        bars = (np.sin(two_pi * (6 * x - t / 24)) > 0.6).astype(np.float32)
        img = img * (1 - 0.4 * bars)
        m = _disc(x, y, 0.8 - 0.6 * ((t / 47) % 1), 0.35, 0.12, 0.004, aspect)
        img = img * (1 - m) + np.array([0.1, 0.4, 0.95], np.float32) * m
        sigma = 0.02
    elif seq == "W":
        # smooth per-channel weights moving with time, plus a disc of W = 1
        img = 0.5 + 0.45 * np.sin(two_pi * (x * (1 + ch) + t / (30 + 10 * ch))) * np.cos(two_pi * (y - t / 60))
        m = _disc(x, y, 0.5 + 0.3 * np.cos(t / 10), 0.5 + 0.3 * np.sin(t / 10), 0.1, 0.05, aspect)
        img = img * (1 - m) + m
        sigma = 0.01
    else:
        raise ValueError(seq)
    img = np.broadcast_to(img, (height, width, 3)).astype(np.float32)
    img += rng.standard_normal((height, width, 3), dtype=np.float32) * np.float32(sigma)
    return np.clip(img, 0.0, 1.0, out=img)


def srgb_to_linear(d: np.ndarray) -> np.ndarray:
    return np.where(d <= 0.04045, d / 12.92, ((d + 0.055) / 1.055) ** 2.4).astype(np.float32)


# --------------------------------------------------------------------------------------------
# writing


def write_frame(path: Path, display: np.ndarray, fmt: str) -> None:
    import OpenImageIO as oiio

    h, w, _ = display.shape
    if fmt in ("exr", "exrtiled"):
        pixels = np.concatenate([srgb_to_linear(display), np.ones((h, w, 1), np.float32)], axis=2)
        spec = oiio.ImageSpec(w, h, 4, oiio.HALF)
        spec.attribute("compression", "zip")
        if fmt == "exrtiled":
            spec.tile_width = spec.tile_height = TILE
    elif fmt == "png":
        pixels = np.round(display * 255).astype(np.uint8)
        spec = oiio.ImageSpec(w, h, 3, oiio.UINT8)
    elif fmt == "png16":
        pixels = np.round(display * 65535).astype(np.uint16)
        spec = oiio.ImageSpec(w, h, 3, oiio.UINT16)
    else:
        raise ValueError(fmt)
    tmp = path.with_name(path.name + ".tmp." + EXT[fmt])  # keep an extension OIIO knows
    out = oiio.ImageOutput.create(str(tmp))
    if out is None or not out.open(str(tmp), spec):
        raise RuntimeError(f"cannot write {tmp}: {oiio.geterror()}")
    try:
        if not out.write_image(np.ascontiguousarray(pixels)):
            raise RuntimeError(f"cannot write {tmp}: {out.geterror()}")
    finally:
        out.close()
    os.replace(tmp, path)


def set_root(root: Path, width: int, height: int, frames: int, seed: int) -> Path:
    return Path(root) / f"seq-{width}x{height}-{frames}f-s{seed}"


def ensure(
    formats=FORMATS,
    *,
    width: int = 1920,
    height: int = 1080,
    frames: int = 48,
    seed: int = 0,
    root: Path = DEFAULT_ROOT,
    threads: int = 2,
    log=print,
) -> dict[str, SeqSet]:
    """Generate (or reuse) the sequences for ``formats``; returns fmt -> SeqSet."""
    base = set_root(root, width, height, frames, seed)
    sets = {f: SeqSet(base / f, f, frames, width, height) for f in formats}
    missing = [f for f, s in sets.items() if not (s.root / ".complete").exists()]
    if not missing:
        return sets
    log(f"generating {', '.join(missing)} test sequences: {frames} frames {width}x{height} in {base} ...")
    for f in missing:
        for seq in SEQUENCES:
            sets[f].dir(seq).mkdir(parents=True, exist_ok=True)

    def one(job):
        seq, frame = job
        d = display_frame(seq, frame, width, height, seed)
        for f in missing:
            write_frame(sets[f].path(seq, frame), d, f)

    jobs = [(s, f) for s in SEQUENCES for f in range(FIRST_FRAME, FIRST_FRAME + frames)]
    with ThreadPoolExecutor(max(1, threads)) as pool:
        for _ in pool.map(one, jobs):
            pass
    for f in missing:
        meta = {"width": width, "height": height, "frames": frames, "seed": seed, "format": f}
        (sets[f].root / ".complete").write_text(json.dumps(meta) + "\n")
    return sets


def link_long_sequence(src: SeqSet, frames: int, distinct: int = 8) -> SeqSet:
    """A ``frames``-long sequence of hard links cycling over the first ``distinct`` frames of src."""
    dst = SeqSet(src.root.parent / f"{src.fmt}-long{frames}", src.fmt, frames, src.width, src.height)
    if (dst.root / ".complete").exists():
        return dst
    distinct = max(1, min(distinct, src.frames))
    for seq in SEQUENCES:
        dst.dir(seq).mkdir(parents=True, exist_ok=True)
        for i in range(frames):
            target = dst.path(seq, FIRST_FRAME + i)
            if target.exists():
                target.unlink()
            os.link(src.path(seq, FIRST_FRAME + i % distinct), target)
    (dst.root / ".complete").write_text(json.dumps({"frames": frames, "links_to": str(src.root)}) + "\n")
    return dst


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="generate the benchmark test sequences")
    ap.add_argument("--width", type=int, default=1920)
    ap.add_argument("--height", type=int, default=1080)
    ap.add_argument("--frames", type=int, default=48)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--formats", default=",".join(FORMATS))
    ap.add_argument("--root", type=Path, default=DEFAULT_ROOT)
    a = ap.parse_args(argv)
    sets = ensure(a.formats.split(","), width=a.width, height=a.height, frames=a.frames, seed=a.seed, root=a.root)
    for f, s in sets.items():
        print(f, s.root)
    return 0


if __name__ == "__main__":
    sys.exit(main())
