"""Render the README's pictures from the bundled sample (run from the repository root):

    python docs/make_readme_images.py

docs/images/sample_frame.png: one frame of T0, T1, W and the composite;
docs/images/blend_linear.png and blend_display.png: the same composite blended in linear light
and on sRGB-encoded values.
"""

from __future__ import annotations

import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from compositor.io.dtype import to_uint  # noqa: E402
from compositor.pipeline.options import RenderOptions  # noqa: E402
from compositor.pipeline.plan import make_plan  # noqa: E402
from compositor.pipeline.runner import FrameRenderer  # noqa: E402

FRAME = 1016
SAMPLE = "sample_sequences"
OUT = os.path.join("docs", "images")


def renderer(blend_space: str) -> FrameRenderer:
    inputs = [os.path.join(SAMPLE, k) for k in ("T0", "T1", "W")]
    scratch = os.path.join(OUT, ".scratch.exr")
    return FrameRenderer(make_plan(*inputs, scratch, RenderOptions(frames=[FRAME], blend_space=blend_space)))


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
    gap = np.full((tiles[0].shape[0], 6, 3), 255, np.uint8)
    row = np.hstack([t for tile in tiles for t in (tile, gap)][:-1])
    cv2.imwrite(os.path.join(OUT, "sample_frame.png"), row)
    for space, r in (("linear", linear), ("display", renderer("display"))):
        composite = r.to_display(r.stages(FRAME)["composite"])
        cv2.imwrite(os.path.join(OUT, f"blend_{space}.png"), labelled(composite, f"--blend-space {space}"))


if __name__ == "__main__":
    main()
