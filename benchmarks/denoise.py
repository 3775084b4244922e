"""Denoise benchmark: W rendered by Cycles at 16 samples per pixel against 1024 samples.

    python -m benchmarks.denoise [--data tests/data/cycles] [--cost-width 1920 --cost-height 1080]
                                 [--no-cost] [--json denoise.json] [--sheet docs/images/denoise.png]

Inputs (``benchmarks/cycles_scene.py`` made them with Blender; committed in tests/data/cycles):
``W16`` and ``W1024`` (the same 8 frames at 16 and 1024 samples), ``T0``, ``T1``; EXR,
scene-linear Rec.709. The blend is the default one (linear, W clamped to [0, 1]).

For each W (the raw 16-sample W, every denoise method, the best plain Gaussian blur):

- ``W dB``: PSNR of W (linear values clamped to [0, 1], as the blend uses them; peak 1) against
  the 1024-sample W, over all frames;
- ``C dB``: PSNR of the composite (sRGB-encoded, clipped to [0, 1], peak 1) against the
  composite made with the 1024-sample W;
- ``flicker``: mean absolute frame-to-frame change of the composite (sRGB-encoded, 0-255 code
  values) in static regions: the pixels where the reference composite changes by less than
  1/255 (every channel) between the two frames. The reference's own figure is the floor;
- ``ms``: time per frame here (160x90), and with ``--cost-*`` the time per frame of a synthetic
  noisy 1080p W (the fastest of three calls after a warm-up call; temporal filters with
  their neighbours), listed
  for the strength-1 rows (the cost hardly depends on the strength).

Filters run as the pipeline runs them: ``Filter(w, FrameContext(guides=..., neighbours=...))``
with the linear T0/T1/W of the frame as guides and the raw neighbouring W frames (the
sequence's ends stop the windows). Each method is run at strengths 0.5-3 and the best by W
PSNR is listed beside its default; the plain Gaussian's sigma is searched the same way.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

ROOT = Path(__file__).resolve().parent.parent
STRENGTHS = (0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0)
SIGMAS_PX = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 2.0, 2.5, 3.0)
#: The chains compared (``{s}`` is replaced by the strength).
METHODS = {
    "denoise guided, guide=w": "denoise=method=guided:guide=w:strength={s}",
    "denoise guided, guide=t1": "denoise=method=guided:guide=t1:strength={s}",
    "denoise bilateral, guide=w": "denoise=method=bilateral:guide=w:strength={s}",
    "denoise bilateral, guide=t1": "denoise=method=bilateral:guide=t1:strength={s}",
    "denoise nlmeans": "denoise=method=nlmeans:strength={s}",
    "denoise nlmeans, radius 2": "denoise=method=nlmeans:radius_px=2:strength={s}",
    "denoise bilateral, guide=w, radius 4": "denoise=method=bilateral:guide=w:radius_px=4:strength={s}",
    "denoise tv": "denoise=method=tv:strength={s}",
    "denoise wavelet": "denoise=method=wavelet:strength={s}",
    "denoise_temporal (flow, 2 frames each side)": "denoise_temporal=strength={s}",
    "denoise_temporal, then nlmeans": "denoise_temporal=strength={s},denoise=method=nlmeans:strength={s}",
    "denoise_temporal, then bilateral": "denoise_temporal=strength={s},denoise=method=bilateral:strength={s}",
}


def read_sequence(folder: Path) -> list[np.ndarray]:
    import OpenImageIO as oiio

    out = []
    for path in sorted(folder.glob("*.exr")):
        buf = oiio.ImageBuf(str(path))
        px = buf.get_pixels(oiio.FLOAT)
        if px is None or buf.has_error:
            raise SystemExit(f"{path}: cannot read: {buf.geterror()}")
        out.append(np.ascontiguousarray(px[:, :, :3], dtype=np.float32))
    if not out:
        raise SystemExit(f"{folder}: no EXR frames (render them with benchmarks/cycles_scene.py)")
    return out


def srgb(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def composite(t0, t1, w) -> np.ndarray:
    w = np.clip(w, 0.0, 1.0)
    return srgb(t0 + w * (t1 - t0))


def psnr(a: list[np.ndarray], b: list[np.ndarray]) -> float:
    mse = np.mean([np.mean((x.astype(np.float64) - y) ** 2) for x, y in zip(a, b)])
    return float(10 * np.log10(1.0 / mse))


def static_masks(ref_c: list[np.ndarray]) -> list[np.ndarray]:
    return [np.all(np.abs(ref_c[i] - ref_c[i - 1]) < 1 / 255, axis=2) for i in range(1, len(ref_c))]


def flicker(cs: list[np.ndarray], masks: list[np.ndarray]) -> float:
    diffs = [np.abs(cs[i] - cs[i - 1])[masks[i - 1]] for i in range(1, len(cs))]
    return float(255 * np.mean(np.concatenate(diffs)))


def run_chain(text: str, ws, t0s, t1s) -> tuple[list[np.ndarray], float]:
    """The chain on every frame, as the pipeline runs it (WStage, raw neighbours); s per frame."""
    from bary_comp import filters
    from bary_comp.filters import FrameContext
    from bary_comp.pipeline.wstage import WStage

    chain = filters.parse(text)
    index = range(len(ws))
    stage = WStage(
        chain,
        list(index),
        lambda i: ws[i],
        lambda i, guides, nbs: FrameContext(frame=i, guides=guides, neighbours=nbs),
        lambda i: {"t0": t0s[i], "t1": t1s[i], "w": ws[i]},
    )
    t = time.perf_counter()
    out = [stage(i) for i in index]
    return out, (time.perf_counter() - t) / len(ws)


def measure(label: str, text: str, data: dict, rows: list) -> dict:
    ws, secs = run_chain(text, data["w"], data["t0"], data["t1"]) if text else (data["w"], 0.0)
    cs = [composite(a, b, w) for a, b, w in zip(data["t0"], data["t1"], ws)]
    row = {
        "method": label,
        "chain": text,
        "w_psnr_db": psnr([np.clip(w, 0.0, 1.0) for w in ws], data["w_ref"]),
        "c_psnr_db": psnr(cs, data["c_ref"]),
        "flicker": flicker(cs, data["masks"]),
        "ms_small": secs * 1e3,
    }
    rows.append(row)
    return row


def cost_1080p(text: str, width: int, height: int) -> float:
    """Seconds per frame of the chain on a synthetic noisy W of the given size."""
    import cv2

    from bary_comp import filters
    from bary_comp.filters import FrameContext

    rng = np.random.default_rng(5)
    yy, xx = np.mgrid[0:height, 0:width].astype(np.float32)
    base = (0.5 + 0.3 * np.sin(xx / 97.0) * np.cos(yy / 61.0))[:, :, None].repeat(3, 2)

    def frame(i):
        return (base + 0.08 * rng.standard_normal(base.shape, dtype=np.float32)).clip(0, 1)

    t = cv2.resize(base, (width, height))
    nbs = {o: frame(o) for o in (-2, -1, 1, 2)}
    w = frame(0)
    nbs[0] = w
    ctx = FrameContext(guides={"t0": 0.5 * t, "t1": t, "w": w}, neighbours=nbs)
    chain = filters.parse(text)
    chain(w, ctx)  # warm-up: lazy imports, first-use caches
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        chain(w, ctx)
        best = min(best, time.perf_counter() - t0)
    return best


def write_sheet(path: Path, data: dict, chains: dict[str, str], frame: int = 4) -> None:
    """One frame: W (top) and the composite (bottom) for each labelled chain (``@w``: the data's
    W as it is), 2x, sRGB PNG."""
    import cv2

    cols = []
    for label, text in chains.items():
        if text.startswith("@"):  # a W of the data as it is
            w = data[text[1:]][frame]
        else:
            w = run_chain(text, data["w"], data["t0"], data["t1"])[0][frame]
        c = composite(data["t0"][frame], data["t1"][frame], w)
        col = np.rint(np.clip(np.concatenate([srgb(w), c], axis=0), 0, 1) * 255).astype(np.uint8)
        col = np.repeat(np.repeat(col, 2, axis=0), 2, axis=1)
        band = np.full((16, col.shape[1], 3), 24, np.uint8)
        cv2.putText(band, label, (3, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.38, (240, 240, 240), 1, cv2.LINE_AA)
        cols += [np.concatenate([band, col], axis=0), np.full((16 + col.shape[0], 4, 3), 16, np.uint8)]
    img = np.concatenate(cols[:-1], axis=1)
    if not cv2.imwrite(str(path), np.ascontiguousarray(img[:, :, ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, 9]):
        raise SystemExit(f"cannot write {path}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=ROOT / "tests" / "data" / "cycles")
    ap.add_argument("--no-cost", action="store_true", help="skip the 1080p cost per frame")
    ap.add_argument("--cost-width", type=int, default=1920)
    ap.add_argument("--cost-height", type=int, default=1080)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--sheet", type=Path, help="write a PNG of frame 5: W and composite per method")
    args = ap.parse_args(argv)

    data = {k: read_sequence(args.data / d) for k, d in (("w", "W16"), ("w_ref", "W1024"), ("t0", "T0"), ("t1", "T1"))}
    data["w_ref"] = [np.clip(w, 0.0, 1.0) for w in data["w_ref"]]
    data["c_ref"] = [composite(a, b, w) for a, b, w in zip(data["t0"], data["t1"], data["w_ref"])]
    data["masks"] = static_masks(data["c_ref"])
    ref_flicker = flicker(data["c_ref"], data["masks"])
    static_share = float(np.mean([m.mean() for m in data["masks"]]))

    from skimage import restoration  # noqa: F401 - imported before timing anything

    rows: list[dict] = []
    measure("16 spp W, no filter", "", data, rows)
    gauss = [measure(f"gaussian {s} px", f"blur=sigma_px={s}", data, []) for s in SIGMAS_PX]
    for key, what in (("w_psnr_db", "W"), ("c_psnr_db", "composite")):
        best = max(gauss, key=lambda r: r[key])
        rows.append({**best, "method": f"best plain Gaussian for {what} PSNR ({best['chain']})"})
    for label, template in METHODS.items():
        measure(label + " (strength 1)", template.format(s=1.0), data, rows)
        tried = [measure(label, template.format(s=s), data, []) for s in STRENGTHS]
        best = max(tried, key=lambda r: r["w_psnr_db"])
        rows.append({**best, "method": f"{label}, best strength ({best['chain']})"})
    if not args.no_cost:
        for row in rows:
            if row["chain"] and "best strength" not in row["method"]:  # same cost as strength 1
                row["ms_1080p"] = cost_1080p(row["chain"], args.cost_width, args.cost_height) * 1e3

    print(
        f"data: {args.data} ({len(data['w'])} frames {data['w'][0].shape[1]}x{data['w'][0].shape[0]}); "
        f"static share {static_share:.0%}; reference flicker {ref_flicker:.3f}"
    )
    print(f"{'method':<92} {'W dB':>6} {'C dB':>6} {'flicker':>7} {'ms':>7} {'ms 1080p':>9}")
    for r in rows:
        cost = f"{r['ms_1080p']:9.0f}" if "ms_1080p" in r else " " * 9
        print(
            f"{r['method']:<92} {r['w_psnr_db']:6.2f} {r['c_psnr_db']:6.2f} {r['flicker']:7.3f} "
            f"{r['ms_small']:7.1f} {cost}"
        )
    if args.sheet:
        best_gauss = max(gauss, key=lambda r: r["w_psnr_db"])["chain"]
        write_sheet(
            args.sheet,
            data,
            {
                "16 spp": "@w",
                "Gaussian " + best_gauss.split("=")[-1] + " px": best_gauss,
                "denoise tv": "denoise=method=tv",
                "denoise nlmeans": "denoise=method=nlmeans",
                "denoise bilateral": "denoise",
                "temporal+bilateral": "denoise_temporal,denoise",
                "1024 spp": "@w_ref",
            },
        )
    if args.json:
        args.json.write_text(
            json.dumps({"reference_flicker": ref_flicker, "static_share": static_share, "rows": rows}, indent=2)
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
