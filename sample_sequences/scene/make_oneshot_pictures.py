"""The pictures of the sample's second path, paintings and layers in, animation out (run from
the repository root):

    python sample_sequences/scene/make_oneshot_pictures.py [--blender-python PATH | --blender PATH]

docs/images/oneshot_layers.png: the layers (layout.png, its colours named by labels.toml) and the
relief ``bary-comp proxy`` builds from them (its --preview); docs/images/oneshot_passes.png: T0,
W at the first and last frame (the light rig's sun moving from the camera's left to its right)
and the composite of the last, as ``bary-comp scene layout.png --labels labels.toml ...``
renders them (240x135, 16 samples, W 32).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile

import cv2

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, ROOT)

from bary_comp.io.dtype import to_uint  # noqa: E402
from bary_comp.pipeline.options import RenderOptions  # noqa: E402
from bary_comp.pipeline.plan import make_plan_for  # noqa: E402
from bary_comp.pipeline.runner import FrameRenderer  # noqa: E402
from bary_comp.recipe import load_recipe  # noqa: E402

HERE = os.path.join(ROOT, "sample_sequences", "scene")
OUT = os.path.join(ROOT, "docs", "images")
FIRST, LAST = 1, 24
#: The command line of the README's second path, less the outputs.
SHAPE = (
    "--labels",
    os.path.join(HERE, "labels.toml"),
    "--camera-tilt-deg",
    "30",
    "--object",
    "Floor:shape=ground:reflection=0.3:motion=ripple:period_frames=24",
    "--object",
    "Glass:transmission=0.9:ior=1.45",
    "--object",
    "Sphere:motion=bob:amplitude_px=3:period_frames=24",
)

sys.path.insert(0, HERE)
from make_pictures import labelled, png, row_of  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--blender-python")
    parser.add_argument("--blender")
    args = parser.parse_args()
    blender = ["--blender-python", args.blender_python] if args.blender_python else []
    blender = ["--blender", args.blender] if args.blender else blender
    env = {**os.environ, "PYTHONPATH": ROOT}
    command = [sys.executable, "-m", "bary_comp"]
    layout = os.path.join(HERE, "layout.png")
    os.makedirs(OUT, exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        relief = os.path.join(work, "relief.png")
        proxy = [*command, "proxy", layout, "-o", os.path.join(work, "proxy.glb"), "--preview", relief]
        subprocess.run([*proxy, *SHAPE], check=True, env=env)
        tiles = [labelled(png("layout.png"), "layers: layout.png + labels.toml"), labelled(png(relief), "the relief")]
        cv2.imwrite(os.path.join(OUT, "oneshot_layers.png"), row_of(tiles))
        passes = os.path.join(work, "passes")
        scene = [*command, "scene", layout, "--t0-painting", os.path.join(HERE, "shadow.png")]
        scene += ["--t1-painting", os.path.join(HERE, "lit.png"), "--passes", passes, "--resolution", "240x135"]
        scene += ["--frames", f"{FIRST},{LAST}", "--samples", "16", "--w-samples", "32"]
        scene += ["--cache", os.path.join(work, "cache"), *blender]
        subprocess.run([*scene, *SHAPE], check=True, env=env)
        recipe = load_recipe(os.path.join(passes, "shot.toml"))
        options = RenderOptions(frames=[FIRST, LAST], fps=recipe.options.fps)
        r = FrameRenderer(make_plan_for(recipe.inputs, os.path.join(work, "c.####.exr"), options))
        first, last = r.stages(FIRST), r.stages(LAST)
        tiles = [
            labelled(to_uint(r.to_display(stages[k]), 8), name)
            for stages, k, name in (
                (first, "t0", "T0 projected on the relief"),
                (first, "w", f"W, frame {FIRST}: the sun at the left"),
                (last, "w", f"W, frame {LAST}: at the right"),
                (last, "composite", f"frame {LAST} of the result"),
            )
        ]
    cv2.imwrite(os.path.join(OUT, "oneshot_passes.png"), row_of(tiles))
    print(f"make_oneshot_pictures: wrote {OUT}/oneshot_layers.png and oneshot_passes.png")


if __name__ == "__main__":
    main()
