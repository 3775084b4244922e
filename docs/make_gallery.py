#!/usr/bin/env python3
"""Render the W-filter gallery: docs/gallery/*.png and docs/gallery.md.

For one frame of the sample sequences (``sample_sequences/T0``, ``T1``, ``W``: 8-bit sRGB PNGs
``lily.####.png``) and for every filter (one representative setting) and every preset, a
labelled contact sheet shows W before, W after and the barycentric composite
``C = T0 + W (T1 - T0)``; the blur sheet also shows the classical ``T1 * W`` beside it.

The blend is done as the pipeline's default does it: in linear light (the PNGs are decoded from
sRGB), W filtered in the linear blend space and clamped to [0, 1] after the chain, the result
encoded back to sRGB. Temporal filters get the neighbouring W frames of the sequence.

    python docs/make_gallery.py                 # frame: the middle of the sequence
    python docs/make_gallery.py --frame 1012 --scale 0.5
    python docs/make_gallery.py --synthetic     # no sample sequences needed (a made-up frame)
"""

from __future__ import annotations

import argparse
import glob
import os
import re
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

from bary_comp import filters  # noqa: E402
from bary_comp.filters import FrameContext, colour  # noqa: E402
from bary_comp.pipeline.blend import composite  # noqa: E402

#: One representative setting per filter (filtergraph text), in listing order.
FILTER_EXAMPLES = {
    "hue": "hue=shift_deg=120.0",
    "saturation": "saturation=factor=2.5",
    "blur": "blur=sigma_px=6.0",
    "dither": "dither=method=floyd-steinberg:levels=2:dot_px=2",
    "temporal": "temporal=radius_frames=3:kind=box:motion=flow",
    "levels": "levels=in_black=0.15:in_white=0.75:gamma=1.3",
    "gamma": "gamma=gamma=2.0",
    "contrast": "contrast=factor=2.5",
    "posterize": "posterize=bands=3:softness=0.15",
    "ramp": "ramp=stops=0.0/0.6/0.7/0.78/1.0:values=0.0/0.1/0.5/0.9/1.0",
    "invert": "invert",
    "clamp": "clamp=lo=0.25:hi=0.6",
    "grain": "grain=strength=0.2:scale_px=2.5",
    "denoise": "denoise=strength=2.0:method=bilateral",
    "denoise_temporal": "denoise_temporal=radius_frames=2",
    "halftone": "halftone=dots_per_100px=14.0",
    "paper": "paper",
    "granulate": "granulate=strength=0.4:scale_px=2.5",
    "darken_edges": "darken_edges=strength=0.8:width_px=3.0",
    "regions": "regions=regions=300",
}


def read_png(path: str) -> np.ndarray:
    import OpenImageIO as oiio

    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    buf = oiio.ImageBuf(path, 0, 0, config)
    px = buf.get_pixels(oiio.FLOAT)
    if px is None or buf.has_error:
        raise SystemExit(f"cannot read {path}: {buf.geterror()}")
    px = np.asarray(px, dtype=np.float32)
    if px.ndim == 2:
        px = px[:, :, None]
    if px.shape[2] == 1:
        px = np.repeat(px, 3, axis=2)
    return np.ascontiguousarray(px[:, :, :3])


def sequence_frames(folder: str) -> dict[int, str]:
    out = {}
    for path in glob.glob(os.path.join(folder, "*.png")):
        m = re.search(r"\.(\d+)\.png$", path)
        if m:
            out[int(m.group(1))] = path
    return out


def synthetic_frames(n: int = 9, h: int = 270, w: int = 480):
    """A made-up T0/T1/W set (textured paintings, a moving soft light as W)."""
    import cv2

    rng = np.random.default_rng(3)

    def painting(tint):
        tex = cv2.GaussianBlur(rng.random((h, w, 3), dtype=np.float32), (0, 0), 1.2)
        return np.clip(np.float32(tint) * (0.6 + 0.8 * tex), 0, 1).astype(np.float32)

    t0, t1 = painting((0.15, 0.2, 0.3)), painting((0.9, 0.7, 0.4))
    yy, xx = np.mgrid[0:h, 0:w].astype(np.float32)
    ws = {}
    for f in range(n):
        cx = 120 + 30 * f
        r = np.hypot(xx - cx, yy - 135) / 110
        base = np.clip(1.2 - r, 0, 1)
        ws[1001 + f] = np.stack([base, base**1.5, base**0.7], axis=2).astype(np.float32)
    return {"T0": {f: t0 for f in ws}, "T1": {f: t1 for f in ws}, "W": ws}, "synthetic frame"


def load_inputs(root: str, frame: int | None, synthetic: bool):
    """Linear T0, T1 and a W frame getter; the frame number; a description of the source."""
    if not synthetic:
        seqs = {k: sequence_frames(os.path.join(root, k)) for k in ("T0", "T1", "W")}
        common = sorted(set(seqs["T0"]) & set(seqs["T1"]) & set(seqs["W"]))
        if not common:
            print(f"no sample sequences under {root}; using a synthetic frame", file=sys.stderr)
            synthetic = True
    if synthetic:
        data, source = synthetic_frames()
        frames = sorted(data["W"])
        frame = frames[len(frames) // 2] if frame is None else frame
        get = lambda label, f: colour.srgb_decode(data[label][f])  # noqa: E731
        return get, frames, frame, source
    frame = common[len(common) // 2] if frame is None else frame
    if frame not in common:
        raise SystemExit(f"frame {frame} is not in the sample sequences ({common[0]}-{common[-1]})")
    cache: dict = {}

    def get(label, f):
        if (label, f) not in cache:
            cache[label, f] = colour.srgb_decode(read_png(seqs[label][f]))
        return cache[label, f]

    name = os.path.basename(seqs["W"][frame])
    return get, common, frame, f"sample_sequences frame {frame} ({name})"


def render_chain(chain, get, frames, frame):
    t0, t1, w = get("T0", frame), get("T1", frame), get("W", frame)
    r = chain.radius_frames
    i = frames.index(frame)
    neighbours = {frames[j] - frame: get("W", frames[j]) for j in range(max(0, i - r), min(len(frames), i + r + 1))}
    ctx = FrameContext(frame=frame, blend_space="linear", guides={"t0": t0, "t1": t1, "w": w}, neighbours=neighbours)
    w_after = np.clip(chain(w, ctx), 0.0, 1.0)
    return t0, t1, w, w_after


def to_panel(linear: np.ndarray, scale: float, label: str) -> np.ndarray:
    import cv2

    img = np.clip(colour.srgb_encode(np.clip(linear, 0.0, 1.0)), 0.0, 1.0)
    if img.shape[2] == 1:
        img = np.repeat(img, 3, axis=2)
    h, w = img.shape[:2]
    size = (max(1, int(round(w * scale))), max(1, int(round(h * scale))))
    img = cv2.resize(img, size, interpolation=cv2.INTER_AREA) if scale != 1 else img
    u8 = np.rint(img * 255).astype(np.uint8)
    band = np.full((18, u8.shape[1], 3), 32, np.uint8)
    cv2.putText(band, label, (5, 13), cv2.FONT_HERSHEY_SIMPLEX, 0.42, (235, 235, 235), 1, cv2.LINE_AA)
    return np.concatenate([band, u8], axis=0)


def sheet(title: str, panels: list[np.ndarray]) -> np.ndarray:
    import cv2

    gap = np.full((panels[0].shape[0], 4, 3), 16, np.uint8)
    row = panels[0]
    for p in panels[1:]:
        row = np.concatenate([row, gap, p], axis=1)
    head = np.full((22, row.shape[1], 3), 16, np.uint8)
    cv2.putText(head, title, (5, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255), 1, cv2.LINE_AA)
    return np.concatenate([head, row], axis=0)


def write_png(path: str, rgb: np.ndarray) -> None:
    import cv2

    if not cv2.imwrite(path, np.ascontiguousarray(rgb[:, :, ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise SystemExit(f"cannot write {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--samples", default=os.path.join(ROOT, "sample_sequences"))
    ap.add_argument("--out", default=os.path.join(ROOT, "docs"))
    ap.add_argument("--frame", type=int, default=None)
    ap.add_argument("--scale", type=float, default=0.5, help="panel scale (default 0.5)")
    ap.add_argument("--synthetic", action="store_true", help="use a made-up frame, not the samples")
    a = ap.parse_args(argv)
    if set(FILTER_EXAMPLES) != set(filters.REGISTRY):
        raise SystemExit("FILTER_EXAMPLES must name every filter")

    get, frames, frame, source = load_inputs(a.samples, a.frame, a.synthetic)
    gallery = os.path.join(a.out, "gallery")
    os.makedirs(gallery, exist_ok=True)
    for old in glob.glob(os.path.join(gallery, "*.png")):
        os.remove(old)

    entries = []
    t0, t1, w = get("T0", frame), get("T1", frame), get("W", frame)
    base = sheet(
        f"inputs: {source}, unfiltered composite",
        [
            to_panel(t0, a.scale, "T0"),
            to_panel(t1, a.scale, "T1"),
            to_panel(w, a.scale, "W"),
            to_panel(composite(t0, t1, np.clip(w, 0, 1)), a.scale, "composite"),
        ],
    )
    write_png(os.path.join(gallery, "inputs.png"), base)
    entries.append(("inputs", "(none)", "inputs.png", "T0, T1, W and their composite, W unfiltered."))

    summaries = {d["name"]: d["summary"] for d in filters.describe() + filters.describe_presets()}
    items = [(name, text, "filter") for name, text in FILTER_EXAMPLES.items()]
    items += [(name, name, "preset") for name in filters.PRESETS]
    for name, text, kind in items:
        chain = filters.parse(text)
        t0, t1, w, w_after = render_chain(chain, get, frames, frame)
        c = composite(t0, t1, w_after)
        panels = [
            to_panel(w, a.scale, "W before"),
            to_panel(w_after, a.scale, "W after"),
            to_panel(c, a.scale, "composite T0+W(T1-T0)"),
        ]
        if name in ("blur", "soft"):
            panels.append(to_panel(t1 * w_after, a.scale, "classical T1*W"))
        title = f"{kind} {name}: {text}" if kind == "preset" else text
        if kind == "preset":
            title += f"  =  {chain}"
        fname = f"{kind}-{name}.png"
        write_png(os.path.join(gallery, fname), sheet(title, panels))
        doc = summaries[name]
        entries.append((f"{kind} {name}", str(chain) if kind == "filter" else f"{name} = {chain}", fname, doc))
        print(f"wrote {fname}")

    total = sum(os.path.getsize(p) for p in glob.glob(os.path.join(gallery, "*.png")))
    lines = [
        "# W filter gallery",
        "",
        f"Made by `python docs/make_gallery.py` from {source}.",
        "",
        "Each sheet shows W before and after the filter and the barycentric composite",
        "`C = T0 + W (T1 - T0)`, blended in linear light",
        "(the default `--blend-space linear`; W clamped to [0, 1] after the chain). The blur sheets",
        "add the classical `T1 * W`, which loses the texture of T0 where W is small, while the",
        "barycentric composite keeps both paintings' brush strokes sharp. The filter strings are",
        "the exact `--w-filter` filtergraphs (see `bary-comp --list-filters`).",
        "",
        f"{len(entries)} images, {total / 1e6:.2f} MB together.",
        "",
    ]
    for title, text, fname, doc in entries:
        lines += [f"## {title}", "", f"`{text}`" + (f" ({doc})" if doc else ""), "", f"![{title}](gallery/{fname})", ""]
    with open(os.path.join(a.out, "gallery.md"), "w", encoding="utf-8") as fh:
        fh.write("\n".join(lines))
    print(f"{len(entries)} images, {total / 1e6:.2f} MB; index: {os.path.join(a.out, 'gallery.md')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
