#!/usr/bin/env python3
"""Paint the sample scene's two paintings from ``layout.png`` (the camera's view in flat colours,
made by ``make_scene.py``), as a painter would paint over a layout:

``lit.png`` (T1)
    the lit painting: warm, saturated, bright, with brush strokes that follow each object's
    outline and a little paper grain;
``shadow.png`` (T0)
    the shadow painting: cool, dark ink washes with ink contours and the same paper.

Both are 8-bit sRGB PNGs of the layout's size, so their aspect is the camera's. Seeded noise
only: painting again gives the same bytes. Needs numpy, OpenCV and OpenImageIO (bary-comp's own).

    python sample_sequences/scene/paint.py [--dir sample_sequences/scene]
"""

from __future__ import annotations

import argparse
import os

import cv2
import numpy as np
import OpenImageIO as oiio

SEED = 2101


def read(path: str) -> np.ndarray:
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise SystemExit(f"paint.py: cannot read {path}: {oiio.geterror()}")
    pixels = inp.read_image(oiio.FLOAT)[:, :, :3]
    inp.close()
    return np.asarray(pixels, np.float32)


def write(path: str, rgb: np.ndarray) -> None:
    h, w, _ = rgb.shape
    spec = oiio.ImageSpec(w, h, 3, oiio.UINT8)
    spec.attribute("oiio:ColorSpace", "sRGB")
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    out.write_image((np.clip(rgb, 0, 1) * 255 + 0.5).astype(np.uint8))
    out.close()


def noise(rng: np.random.Generator, shape: tuple[int, int], sigma_px: float) -> np.ndarray:
    """Smooth noise in [-1, 1] of about ``sigma_px`` grain."""
    field = cv2.GaussianBlur(rng.standard_normal(shape).astype(np.float32), (0, 0), sigma_px)
    return field / (np.abs(field).max() + 1e-6)


def strokes(rng: np.random.Generator, shape: tuple[int, int], length_px: int, angle_deg: float) -> np.ndarray:
    """Brush strokes: noise smeared along one direction, in [-1, 1]."""
    kernel = np.zeros((length_px, length_px), np.float32)
    kernel[length_px // 2, :] = 1.0 / length_px
    turn = cv2.getRotationMatrix2D((length_px / 2 - 0.5, length_px / 2 - 0.5), angle_deg, 1.0)
    kernel = cv2.warpAffine(kernel, turn, (length_px, length_px))
    field = cv2.filter2D(rng.standard_normal(shape).astype(np.float32), -1, kernel / kernel.sum())
    return field / (np.abs(field).max() + 1e-6)


def edges(layout: np.ndarray) -> np.ndarray:
    """Where the flat colours change: 1 on an outline, 0 inside a region, softened."""
    gx, gy = cv2.Sobel(layout, cv2.CV_32F, 1, 0), cv2.Sobel(layout, cv2.CV_32F, 0, 1)
    edge = np.clip(np.hypot(gx, gy).max(axis=2) * 4.0, 0, 1)  # any channel's change: hue edges too
    return cv2.GaussianBlur(edge, (0, 0), 0.8)


def paint(layout: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(SEED)
    h, w, _ = layout.shape
    paper = 0.04 * noise(rng, (h, w), 0.7)[..., None]
    grey = layout.mean(axis=2, keepdims=True)
    # lit: warmer and more saturated than the layout, strokes along the diagonal
    saturated = np.clip(grey + 1.35 * (layout - grey), 0, 1)
    warm = saturated * np.array([1.08, 1.0, 0.86], np.float32) + np.array([0.06, 0.04, 0.0], np.float32)
    stroke = 0.09 * strokes(rng, (h, w), 15, 35.0)[..., None]
    lit = np.clip(warm * (1.0 + stroke) + paper + 0.05, 0, 1)
    # shadow: a cool ink wash, darker, desaturated, with ink contours
    ink = np.array([0.10, 0.12, 0.22], np.float32)
    wash = 0.30 * (grey + 0.35 * (layout - grey)) + 0.55 * ink
    blotch = 0.06 * noise(rng, (h, w), 6.0)[..., None]
    contour = edges(layout)[..., None]
    shadow = np.clip((wash + blotch + paper) * (1.0 - 0.75 * contour), 0, 1)
    return shadow, lit


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--dir", default=os.path.dirname(os.path.abspath(__file__)))
    args = parser.parse_args()
    shadow, lit = paint(read(os.path.join(args.dir, "layout.png")))
    write(os.path.join(args.dir, "shadow.png"), shadow)
    write(os.path.join(args.dir, "lit.png"), lit)
    print(f"paint.py: wrote shadow.png and lit.png in {args.dir}")


if __name__ == "__main__":
    main()
