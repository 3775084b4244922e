"""Render the README's pictures from the bundled sample (run from the repository root):

    python docs/make_readme_images.py

docs/images/sample_frame.png: one frame of T0, T1, W and the composite;
docs/images/blend_linear.png and blend_display.png: the same composite blended in linear light
and on sRGB-encoded values;
docs/images/lights.png: one light, two lights (the sun and the rim light) and a three-painting ramp
(T0, Tmid, T1 along W);
docs/images/weight_policy.png: the two lights under --weights normalize and clamp, and their difference.
"""

from __future__ import annotations

import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bary_comp.io.dtype import to_uint  # noqa: E402
from bary_comp.pipeline.inputs import Inputs, Light, Ramp, light_inputs, ramp_inputs  # noqa: E402
from bary_comp.pipeline.options import RenderOptions  # noqa: E402
from bary_comp.pipeline.plan import make_plan, make_plan_for  # noqa: E402
from bary_comp.pipeline.runner import FrameRenderer  # noqa: E402

FRAME = 1016
SAMPLE = "sample_sequences"
OUT = os.path.join("docs", "images")


def renderer(blend_space: str) -> FrameRenderer:
    inputs = [os.path.join(SAMPLE, k) for k in ("T0", "T1", "W")]
    scratch = os.path.join(OUT, ".scratch.exr")
    return FrameRenderer(make_plan(*inputs, scratch, RenderOptions(frames=[FRAME], blend_space=blend_space)))


def sample(name: str) -> str:
    return os.path.join(SAMPLE, name)


def two_lights(options: RenderOptions) -> Inputs:
    lights = [Light("sun", sample("T1"), sample("W")), Light("rim", sample("T1_rim"), sample("W_rim"))]
    return light_inputs(sample("T0"), lights, options)


def composite_of(inputs: Inputs, options: RenderOptions) -> np.ndarray:
    """One frame of a composite of any inputs, as an 8-bit render shows it."""
    scratch = os.path.join(OUT, ".scratch.exr")
    r = FrameRenderer(make_plan_for(inputs, scratch, options))
    return r.to_display(r.stages(FRAME)["composite"])


def row_of(tiles: list[np.ndarray]) -> np.ndarray:
    gap = np.full((tiles[0].shape[0], 6, 3), 255, np.uint8)
    return np.hstack([t for tile in tiles for t in (tile, gap)][:-1])


def labelled(image: np.ndarray, text: str) -> np.ndarray:
    codes = cv2.cvtColor(to_uint(image, 8), cv2.COLOR_RGB2BGR)
    bar = np.full((26, codes.shape[1], 3), 32, np.uint8)
    cv2.putText(bar, text, (8, 18), cv2.FONT_HERSHEY_SIMPLEX, 0.55, (235, 235, 235), 1, cv2.LINE_AA)
    return np.vstack([bar, codes])


def main() -> None:
    os.makedirs(OUT, exist_ok=True)
    linear = renderer("linear")
    stages = linear.stages(FRAME)
    tiles = [
        labelled(linear.to_display(stages[k]), name)
        for k, name in (
            ("t0", "T0: shadow painting"),
            ("t1", "T1: lit painting"),
            ("w", "W: weights render"),
            ("composite", "C = T1*W + T0*(1-W)"),
        )
    ]
    cv2.imwrite(os.path.join(OUT, "sample_frame.png"), row_of(tiles))
    for space, r in (("linear", linear), ("display", renderer("display"))):
        composite = r.to_display(r.stages(FRAME)["composite"])
        cv2.imwrite(os.path.join(OUT, f"blend_{space}.png"), labelled(composite, f"--blend-space {space}"))

    options = RenderOptions(frames=[FRAME])
    ramp = ramp_inputs([sample("T0"), sample("Tmid"), sample("T1")], sample("W"), Ramp((0.0, 0.5, 1.0)), options)
    tiles = [
        labelled(linear.to_display(stages["composite"]), "one light: T0 T1 W"),
        labelled(composite_of(two_lights(options), options), "two lights: + T1_rim W_rim"),
        labelled(composite_of(ramp, options), "ramp: T0 Tmid T1 along W"),
    ]
    cv2.imwrite(os.path.join(OUT, "lights.png"), row_of(tiles))
    shown = {}
    for policy in ("normalize", "clamp"):
        options = RenderOptions(frames=[FRAME], weights=policy)
        shown[policy] = composite_of(two_lights(options), options)
    # The sample's weights are 8-bit, in [0, 1]: free gives clamp's picture, so the third tile
    # shows where the sum of the two lights' weights passed 1 and normalize pulled it back.
    difference = np.abs(shown["clamp"] - shown["normalize"]) * 4.0
    tiles = [labelled(image, f"--weights {policy}") for policy, image in shown.items()]
    tiles.append(labelled(difference, "|clamp - normalize| x 4"))
    cv2.imwrite(os.path.join(OUT, "weight_policy.png"), row_of(tiles))


if __name__ == "__main__":
    main()
