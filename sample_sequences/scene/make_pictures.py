"""The pictures of the sample scene's README section (run from the repository root):

    python sample_sequences/scene/make_pictures.py [--blender-python PATH | --blender PATH]

docs/images/scene_paintings.png: the layout (the camera's view in flat colours) and the two
paintings painted over it; docs/images/scene_passes.png: frame 12 of T0, T1 and W as
``bary-comp scene`` renders them (480x270, 32 samples, W 128) and the composite.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

import cv2
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)

from bary_comp.io.dtype import to_uint  # noqa: E402
from bary_comp.pipeline.options import RenderOptions  # noqa: E402
from bary_comp.pipeline.plan import make_plan_for  # noqa: E402
from bary_comp.pipeline.runner import FrameRenderer  # noqa: E402
from bary_comp.recipe import load_recipe  # noqa: E402

HERE = os.path.join(ROOT, "sample_sequences", "scene")
OUT = os.path.join(ROOT, "docs", "images")
FRAME = 12


def labelled(codes_rgb: np.ndarray, text: str) -> np.ndarray:
    codes = cv2.cvtColor(codes_rgb, cv2.COLOR_RGB2BGR)
    bar = np.full((26, codes.shape[1], 3), 32, np.uint8)
    cv2.putText(bar, text, (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (235, 235, 235), 1, cv2.LINE_AA)
    return np.vstack([bar, codes])


def row_of(tiles: list[np.ndarray]) -> np.ndarray:
    gap = np.full((tiles[0].shape[0], 6, 3), 255, np.uint8)
    return np.hstack([t for tile in tiles for t in (tile, gap)][:-1])


def png(name: str) -> np.ndarray:
    return cv2.cvtColor(cv2.imread(os.path.join(HERE, name), cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--blender-python")
    parser.add_argument("--blender")
    args = parser.parse_args()
    blender = ["--blender-python", args.blender_python] if args.blender_python else []
    blender = ["--blender", args.blender] if args.blender else blender
    os.makedirs(OUT, exist_ok=True)
    tiles = [
        labelled(png("layout.png"), "layout (make_scene.py)"),
        labelled(png("shadow.png"), "shadow.png: the T0 painting"),
        labelled(png("lit.png"), "lit.png: the T1 painting"),
    ]
    cv2.imwrite(os.path.join(OUT, "scene_paintings.png"), row_of(tiles))
    with tempfile.TemporaryDirectory() as work:
        passes = os.path.join(work, "passes")
        subprocess.run(
            [
                sys.executable,
                "-m",
                "bary_comp",
                "scene",
                os.path.join(HERE, "still-life.blend"),
                "--t0-painting",
                os.path.join(HERE, "shadow.png"),
                "--t1-painting",
                os.path.join(HERE, "lit.png"),
                "--passes",
                passes,
                "--frames",
                str(FRAME),
                "--samples",
                "32",
                "--w-samples",
                "128",
                "--cache",
                os.path.join(work, "cache"),
                *blender,
            ],
            check=True,
            env={**os.environ, "PYTHONPATH": ROOT},
        )
        recipe = load_recipe(os.path.join(passes, "shot.toml"))
        options = RenderOptions(frames=[FRAME], fps=recipe.options.fps)
        r = FrameRenderer(make_plan_for(recipe.inputs, os.path.join(work, "c.####.exr"), options))
        stages = r.stages(FRAME)
        tiles = [
            labelled(to_uint(r.to_display(stages[k]), 8), name)
            for k, name in (
                ("t0", "T0: the shadow painting projected"),
                ("t1", "T1: the lit painting projected"),
                ("w", "W: the sun on plain white"),
                ("composite", "C = T1*W + T0*(1-W)"),
            )
        ]
    cv2.imwrite(os.path.join(OUT, "scene_passes.png"), row_of(tiles))
    print(f"make_pictures: wrote {OUT}/scene_paintings.png and scene_passes.png")


if __name__ == "__main__":
    main()
