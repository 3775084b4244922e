"""``bary-comp proxy`` on a painting's worth of layers: time, mesh size, outline error.

    python -m benchmarks.proxy                    # 2048x1152, 12 layers, 3 runs
    python -m benchmarks.proxy --size 1024x576 --runs 1 --no-blender

Builds a 12-layer PSD (psd-tools) of smooth random shapes with anti-aliased edges: a sky and a
hill (flat), water (a ground), boulders, bushes and trees standing on it, a boat and a bird, with
overlaps the layer order resolves. Then, alternating nothing (one process, the machine as it is):
``build_proxy`` (PSD read, outlines, Poisson solves, triangulation, depths) and ``write_glb``,
each timed, the median of ``--runs``. Mesh size: the triangles of every object. Outline error:
the glTF rendered by Blender (Cycles, one sample at each pixel centre, each object its own
emission colour, tests/proxy/blender_id_render.py) against the layers' masks in depth order:
pixels that differ, and how many of them lie more than a pixel from the outline of the object
expected or the one rendered (the goal: none).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import ndimage

from bary_comp.objects import parse_object_options
from bary_comp.proxy import ProxyOptions, build_proxy, write_glb
from bary_comp.proxy.blend import SCRIPT

ROOT = Path(__file__).resolve().parents[1]


def _blob(shape, cx, cy, rx, ry, rough, rng):
    """A smooth random blob (float [0, 1], anti-aliased edge about a pixel wide)."""
    h, w = shape
    yy, xx = np.mgrid[:h, :w].astype(np.float32) + 0.5
    r = np.hypot((xx - cx) / rx, (yy - cy) / ry)
    noise = ndimage.gaussian_filter(rng.standard_normal((h // 8 + 1, w // 8 + 1)).astype(np.float32), 2.0)
    noise = ndimage.zoom(noise, 8, order=1)[:h, :w]
    field = (1.0 - r + rough * noise / (np.abs(noise).max() + 1e-9)) * min(rx, ry)
    return np.clip(field + 0.5, 0.0, 1.0)


def make_layers(width: int, height: int, seed: int = 1) -> dict[str, np.ndarray]:
    """Twelve layers, nearest first, each a float mask of the picture's size."""
    rng = np.random.default_rng(seed)
    shape = (height, width)
    yy = np.mgrid[:height, :width][0] + 0.5
    s = width / 2048
    horizon = 0.42 * height
    layers = {
        "bird": _blob(shape, 1500 * s, 180 * s, 60 * s, 25 * s, 0.3, rng),
        "boat": _blob(shape, 700 * s, 900 * s, 220 * s, 70 * s, 0.15, rng),
        "reed": _blob(shape, 1800 * s, 850 * s, 30 * s, 200 * s, 0.3, rng),
        "boulder": _blob(shape, 300 * s, 820 * s, 170 * s, 120 * s, 0.25, rng),
        "bush": _blob(shape, 1250 * s, 660 * s, 200 * s, 110 * s, 0.4, rng),
        "tree": np.maximum(
            _blob(shape, 1050 * s, 330 * s, 190 * s, 210 * s, 0.45, rng),
            _blob(shape, 1050 * s, 560 * s, 28 * s, 140 * s, 0.1, rng),
        ),
        "pine": _blob(shape, 1650 * s, 420 * s, 70 * s, 200 * s, 0.3, rng),
        "rock": _blob(shape, 450 * s, 560 * s, 120 * s, 60 * s, 0.3, rng),
        "hill": np.clip(_blob(shape, 600 * s, 560 * s, 800 * s, 220 * s, 0.2, rng) * (yy < 640 * s), 0, 1),
        "water": np.clip((yy - 600 * s) + 0.5, 0, 1) * np.ones(shape),
        "cloud": _blob(shape, 500 * s, 150 * s, 260 * s, 70 * s, 0.35, rng),
        "sky": np.clip(horizon + 200 * s - yy + 0.5, 0, 1) * np.ones(shape),
    }
    return {k: v.astype(np.float32) for k, v in layers.items()}


def write_psd(layers: dict[str, np.ndarray], path: Path) -> None:
    from psd_tools import PSDImage

    h, w = next(iter(layers.values())).shape
    psd = PSDImage.new("RGB", (w, h))
    colour = np.random.default_rng(7)
    for name, mask in reversed(layers.items()):  # bottom layer first
        rgba = np.empty((h, w, 4), np.float32)
        rgba[..., :3] = colour.uniform(0.2, 0.9, 3)
        rgba[..., 3] = mask
        psd.create_pixel_layer_from_array(rgba, name=name)
    psd.save(str(path))


OBJECTS = ["water:shape=ground:reflection=0.6", "sky:shape=flat", "cloud:shape=flat", "hill:relief_px=40:round=0.5"]


def outline_error(proxy, glb: Path, masks: list[np.ndarray], work: Path) -> dict[str, int] | None:
    blender = shutil.which("blender")
    if blender is None:
        return None
    import OpenImageIO as oiio

    image = work / "id.exr"
    script = ROOT / "tests" / "proxy" / "blender_id_render.py"
    cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "3", "--python", str(script), "--"]
    subprocess.run(cmd + [str(glb), str(SCRIPT.parent), str(image)], check=True, capture_output=True, timeout=900)
    ids = np.round(oiio.ImageBuf(str(image)).get_pixels(oiio.FLOAT)[:, :, 0] * 16).astype(int) - 1
    expected = np.full(ids.shape, -1)
    for k in reversed(range(len(masks))):
        expected[masks[k] > 0.5] = k
    wrong = ids != expected
    near = np.zeros_like(wrong)
    for mask in masks:
        inside = mask > 0.5
        near |= ndimage.binary_dilation(inside) & ~ndimage.binary_erosion(inside, border_value=1)
    return {"pixels_differing": int(wrong.sum()), "beyond_one_pixel": int((wrong & ~near).sum())}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="2048x1152")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--cell-px", type=int, default=4)
    parser.add_argument("--no-blender", action="store_true")
    parser.add_argument("--json", type=Path)
    args = parser.parse_args(argv)
    width, height = map(int, args.size.split("x"))
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        layers = make_layers(width, height)
        psd = work / "painting.psd"
        write_psd(layers, psd)
        options = ProxyOptions(objects=parse_object_options(OBJECTS), cell_px=args.cell_px)
        builds, writes = [], []
        for _ in range(args.runs):
            start = time.perf_counter()
            proxy = build_proxy(psd, options)
            middle = time.perf_counter()
            write_glb(proxy, work / "proxy.glb")
            builds.append(middle - start)
            writes.append(time.perf_counter() - middle)
        result = {
            "size": args.size,
            "layers": len(layers),
            "cell_px": args.cell_px,
            "build_s": statistics.median(builds),
            "write_glb_s": statistics.median(writes),
            "total_s": statistics.median(b + w for b, w in zip(builds, writes)),
            "triangles": proxy.triangles,
            "vertices": sum(len(o.vertices) for o in proxy.objects),
            "largest_object_triangles": max(len(o.faces) for o in proxy.objects),
            "glb_mib": (work / "proxy.glb").stat().st_size / 2**20,
            "notes": len(proxy.notes),
        }
        if not args.no_blender:
            result["outline"] = outline_error(proxy, work / "proxy.glb", [layers[n] for n in proxy.names], work)
        for obj in proxy.objects:
            result.setdefault("per_object_triangles", {})[obj.name] = len(obj.faces)
    print(json.dumps(result, indent=2))
    if args.json:
        args.json.write_text(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
