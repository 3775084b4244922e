"""``bary-comp preview``: one PNG contact sheet of a frame's stages, to judge a W chain quickly.

Each row is one frame: T0, T1, W, W after the chain and the composite, labelled, in display
colour (sRGB-encoded, as a PNG or video output shows them). ``--compare`` adds W and the
composite of a second chain to each row, for a before/after. Several lights or a ramp
(:func:`make_preview_for`) give one column per painting and weight, each weight after its
chain, and the composite. Only the frames shown (and the W
neighbours a temporal filter needs) are decoded: the plan is made for those frames alone.

The stages come from :meth:`FrameStages.stages`, the code path of a real render, at full
resolution; tiles are only downscaled afterwards, so a blur of 3 px looks as it will in the
render. The sheet is written atomically and never over an input.
"""

from __future__ import annotations

import dataclasses
import os
import threading
from collections import OrderedDict
from collections.abc import Sequence

import numpy as np

from bary_comp.colour.config import SRGB
from bary_comp.colour.convert import conversion
from bary_comp.colour.transfer import linear_to_srgb, linear_to_srgb_uint8
from bary_comp.errors import RenderError, UsageError
from bary_comp.io import tempfiles
from bary_comp.io.dtype import to_uint
from bary_comp.io.output_safety import check_outputs
from bary_comp.io.png import encode_png
from bary_comp.pipeline.inputs import Inputs, three_inputs
from bary_comp.pipeline.load import input_loaders
from bary_comp.pipeline.plan import as_chain, plan_for
from bary_comp.pipeline.runner import FrameStages

#: Background and label colours of the sheet (8-bit RGB).
_BG = (30, 30, 30)
_LABEL_BG = (48, 48, 48)
_TEXT = (235, 235, 235)
_LABEL_H = 22
_GAP = 4
_FONT_SCALE = 0.45
LOADER_BUDGET = 256 * 2**20  # bytes of decoded frames kept per input


class CachedLoader:
    """An :class:`InputLoader` with an LRU of decoded frames (it keeps only the last one).

    A frame's stages read W once for the blend and again for a temporal filter's window, and
    the tuner re-filters the same frames over and over; each frame is decoded once.
    """

    def __init__(self, loader, budget: int = LOADER_BUDGET):
        self._loader = loader
        self.plan = loader.plan
        self._budget = budget
        self._items: OrderedDict = OrderedDict()
        self._bytes = 0
        self._lock = threading.Lock()

    def load(self, frame: int):
        key = self.plan.source_frame(frame)
        with self._lock:
            layer = self._items.get(key)
            if layer is not None:
                self._items.move_to_end(key)
                return layer
        layer = self._loader.load(frame)
        size = layer.colour.nbytes + (layer.alpha.nbytes if layer.alpha is not None else 0)
        with self._lock:
            if key not in self._items:
                self._items[key] = layer
                self._bytes += size
            while self._bytes > self._budget and len(self._items) > 2:
                _, old = self._items.popitem(last=False)
                self._bytes -= old.colour.nbytes + (old.alpha.nbytes if old.alpha is not None else 0)
        return layer


def cached_loaders(plan) -> dict:
    """Frame-caching loaders for the three inputs of ``plan``, to share between renderers."""
    loaders = input_loaders(plan.inputs, plan.width, plan.height, alpha=True)
    return {label: CachedLoader(loader) for label, loader in loaders.items()}


def display_uint8(renderer, array: np.ndarray) -> np.ndarray:
    """A working-space stage as 8-bit sRGB RGB (grey stages repeated to three channels), the codes
    an 8-bit sRGB render writes: from linear Rec.709 by the render's fused encoder."""
    array = np.ascontiguousarray(array, dtype=np.float32)
    plan = renderer.plan
    if conversion(plan.config, plan.working.name, SRGB).kernel is linear_to_srgb:
        codes = linear_to_srgb_uint8(array)
    else:
        codes = to_uint(renderer.to_display(array), 8)
    return np.repeat(codes, 3, axis=2) if codes.shape[2] == 1 else codes


def downscale(image: np.ndarray, max_width: int | None) -> np.ndarray:
    """``image`` no wider than ``max_width`` (area averaging; never enlarged)."""
    import cv2

    h, w = image.shape[:2]
    if not max_width or w <= max_width:
        return image
    new_w = max(1, int(max_width))
    new_h = max(1, round(h * new_w / w))
    return cv2.resize(image, (new_w, new_h), interpolation=cv2.INTER_AREA)


def _fit(text: str, width: int) -> str:
    import cv2

    def size(t: str) -> int:
        return cv2.getTextSize(t, cv2.FONT_HERSHEY_SIMPLEX, _FONT_SCALE, 1)[0][0]

    text = text.encode("ascii", "replace").decode("ascii")
    if size(text) <= width:
        return text
    while text and size(text + "...") > width:
        text = text[:-1]
    return text + "..."


def _put(canvas: np.ndarray, text: str, x: int, y: int, width: int) -> None:
    import cv2

    cv2.putText(canvas, _fit(text, width), (x, y), cv2.FONT_HERSHEY_SIMPLEX, _FONT_SCALE, _TEXT, 1, cv2.LINE_AA)


def _wrap(text: str, width_px: int) -> list[str]:
    """Break a long chain at commas so it fits the sheet's width."""
    import cv2

    def fits(t: str) -> bool:
        return cv2.getTextSize(t, cv2.FONT_HERSHEY_SIMPLEX, _FONT_SCALE, 1)[0][0] <= width_px

    lines, current = [], ""
    for piece in text.split(","):
        candidate = f"{current},{piece}" if current else piece
        if current and not fits(candidate):
            lines.append(current + ",")
            current = piece
        else:
            current = candidate
    lines.append(current)
    return lines


def compose_sheet(rows: Sequence[Sequence[tuple[str, np.ndarray]]], footer: Sequence[str] = ()) -> np.ndarray:
    """Tiles (label, 8-bit RGB image) in rows, a label strip above each, footer lines below."""
    tile_h = max(img.shape[0] for row in rows for _, img in row)
    tile_w = max(img.shape[1] for row in rows for _, img in row)
    cols = max(len(row) for row in rows)
    width = _GAP + cols * (tile_w + _GAP)
    wrapped = [line for text in footer for line in _wrap(text, width - 2 * _GAP)]
    height = _GAP + len(rows) * (_LABEL_H + tile_h + _GAP) + len(wrapped) * 18 + (_GAP if wrapped else 0)
    canvas = np.empty((height, width, 3), np.uint8)
    canvas[:] = _BG
    for r, row in enumerate(rows):
        top = _GAP + r * (_LABEL_H + tile_h + _GAP)
        for c, (label, img) in enumerate(row):
            left = _GAP + c * (tile_w + _GAP)
            canvas[top : top + _LABEL_H, left : left + tile_w] = _LABEL_BG
            _put(canvas, label, left + 4, top + _LABEL_H - 7, tile_w - 8)
            h, w = img.shape[:2]
            canvas[top + _LABEL_H : top + _LABEL_H + h, left : left + w] = img
    y = _GAP + len(rows) * (_LABEL_H + tile_h + _GAP) + 13
    for line in wrapped:
        _put(canvas, line, _GAP, y, width - 2 * _GAP)
        y += 18
    return canvas


def _chain_label(chain) -> str:
    return str(chain) or "(no filters)"


def sheet_rows(plan, frames: Sequence[int], chains: Sequence, tile_width: int | None):
    """Render the stages of each frame for each chain; rows of (label, tile).

    A row holds the inputs as read (the base, each painting, each weight: T0, T1, W with one
    light), then for each chain the weights after it and the composite. ``chains`` replace the
    first weight's chain (W's); the other weights keep their own."""
    loaders = cached_loaders(plan)  # decoded inputs are shared between the chains
    renderers = [FrameStages(dataclasses.replace(plan, chain=chain), loaders=loaders) for chain in chains]
    names = ("A", "B") if len(chains) > 1 else ("",)
    specs = plan.specs
    weights = [spec.label for spec in specs.weights]
    # "after chain": after the clamp too; with several lights, after the weight policy as well.
    after = "after chain" if specs.is_three or specs.ramp is not None else "as blended"
    rows = []
    for frame in frames:
        row = []
        for i, (renderer, name) in enumerate(zip(renderers, names)):
            stages = renderer.stages(frame)
            if i == 0:
                shown = [stages["t0"], *stages["paintings"], *stages["weights"]]
                for spec, image in zip(specs, shown, strict=True):
                    row.append((f"{spec.label}  {frame}", downscale(display_uint8(renderer, image), tile_width)))
            suffix = f" {name}" if name else ""
            for label, image in zip(weights, stages["weights_filtered"], strict=True):
                row.append((f"{label} {after}{suffix}", downscale(display_uint8(renderer, image), tile_width)))
            row.append((f"composite{suffix}", downscale(display_uint8(renderer, stages["composite"]), tile_width)))
        rows.append(row)
    return rows


def _input_files(plan) -> set[str]:
    """Every file of the three inputs, not only the frames shown (a sheet must not replace any)."""
    files: set[str] = set()
    for ip in plan.inputs.values():
        src = ip.source
        paths = [src.still_path] if src.is_still else [src.path(f) for f in src.frames]
        files.update(os.path.realpath(p) for p in paths)
    return files


def check_sheet_path(path: str, plan, t_specs: Sequence[str], overwrite: bool) -> None:
    """Refuse a sheet path that is not .png, then what every output refuses (check_outputs)."""
    if os.path.splitext(path)[1].lower() != ".png":
        raise UsageError(f"-o: the contact sheet is a PNG; give a name ending in .png, not {path}")
    check_outputs(
        [path], _input_files(plan), [s for s in t_specs if os.path.isdir(s)], replace=overwrite, example="sheet.png"
    )


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` under a temporary name beside ``path``, then rename it into place."""
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
    except OSError as exc:
        raise RenderError(f"cannot create the output folder ({exc.strerror})", path=folder) from None
    tempfiles.write_atomic(path, data)


def make_preview(
    t0: str,
    t1: str,
    w: str,
    output: str,
    frames: Sequence[int],
    options,
    *,
    compare=None,
    tile_width: int | None = 640,
    overwrite: bool = False,
) -> dict:
    """Write the contact sheet of T0, T1 and W (W's chain: ``options.chain``); return a summary
    (path, frames, chains, size)."""
    return make_preview_for(
        three_inputs(t0, t1, w, options),
        output,
        frames,
        options,
        compare=compare,
        tile_width=tile_width,
        overwrite=overwrite,
    )


def make_preview_for(
    inputs: Inputs,
    output: str,
    frames: Sequence[int],
    options,
    *,
    compare=None,
    tile_width: int | None = 640,
    overwrite: bool = False,
) -> dict:
    """Write the contact sheet of any inputs (one light, several lights, a ramp: one column per
    input, per weight after its chain and the composite); ``compare``: a second chain for the
    one weight (W), beside the first. Return a summary (path, frames, chains, size)."""
    frames = list(dict.fromkeys(int(f) for f in frames))
    if not frames:
        raise UsageError("--frame: give at least one frame")
    if compare is not None and len(inputs.weights) > 1:
        raise UsageError("--compare: a second chain is compared for one weight (W), not several lights")

    first = inputs.weights[0]
    chain = as_chain(first.chain)
    chains = [chain] if compare is None else [chain, compare]
    # The plan reads the W neighbours of the widest temporal window of the chains shown.
    widest = max(chains, key=lambda c: c.radius_frames)
    specs = dataclasses.replace(inputs, weights=(dataclasses.replace(first, chain=widest), *inputs.weights[1:]))
    plan = plan_for(specs, dataclasses.replace(options, frames=frames))
    check_sheet_path(output, plan, [spec.path for spec in inputs], overwrite)
    rows = sheet_rows(plan, frames, chains, tile_width)
    if len(inputs.weights) > 1:
        footer = [f"W chains: {plan.chain_text or '(no filters)'}"]
    elif compare is None:
        footer = [f"W chain: {_chain_label(chain)}"]
    else:
        footer = [f"A: {_chain_label(chain)}", f"B: {_chain_label(compare)}"]
    if inputs.ramp is not None:
        knots = ", ".join(
            f"{spec.label} at {k:g}" for spec, k in zip([inputs.base, *inputs.paintings], inputs.ramp.knots)
        )
        footer.append(f"ramp ({inputs.ramp.basis}): {knots}")
    elif len(inputs.weights) > 1:
        footer.append(f"weights: {plan.options.weights}")
    footer.append(f"blend {plan.options.blend_space} in {plan.working.name}; shown in sRGB")
    sheet = compose_sheet(rows, footer)
    write_atomic(output, encode_png(sheet, level=6))
    return {
        "output": output,
        "frames": frames,
        "chains": [str(c) for c in chains],
        "width": int(sheet.shape[1]),
        "height": int(sheet.shape[0]),
    }
