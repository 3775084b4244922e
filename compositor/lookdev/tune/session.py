"""The tuner's state: one plan of the inputs, rendered through whatever chain the page asks for.

Why a session object: moving a slider re-filters the same frame many times a second, so the
decoded inputs are kept (a small per-input cache, shared by every chain), finished views are
kept (a byte-bounded cache keyed by frame and canonical chain text), and concurrent requests
for the same view wait for one computation instead of starting their own.

Stages are computed at full resolution, exactly as a render would (filters measure sizes in
pixels), and only then downscaled for the page, so what the page shows is the render.
"""

from __future__ import annotations

import dataclasses
import shlex
import threading
from collections import OrderedDict
from pathlib import Path

import numpy as np

import filters
from compositor.errors import BaryCompError
from compositor.io.sequence import format_frames
from compositor.lookdev.preview import cached_loaders, display_uint8, downscale, encode_png
from compositor.pipeline.once import compute_once
from compositor.pipeline.plan import plan_inputs
from compositor.pipeline.runner import FrameStages
from compositor.version import __version__
from filters.params import params_of

VIEWS = ("composite", "w", "w_filtered", "t0", "t1")
FORMATS = {"png": "image/png", "jpeg": "image/jpeg"}
_VIEW_BUDGET = 512 * 2**20  # bytes of finished views kept


class RequestError(Exception):
    """A bad request from the page (HTTP 400): the message is shown to the user."""


def chain_json(chain) -> list[dict]:
    """A chain as the page edits it: every filter with all of its option values."""
    out = []
    for f in chain:
        values = {}
        for p in params_of(type(f)):
            v = getattr(f, p.name)
            values[p.name] = list(v) if isinstance(v, tuple) else v
        out.append({"name": f.name, "values": values})
    return out


class TuneSession:
    """Renders frames of one plan through chains given as filtergraph text."""

    def __init__(self, t0: str, t1: str, w: str, options, *, save_path: str | Path = "look.toml",
                 preview_width: int = 640, command_prefix: str | None = None, view_budget: int = _VIEW_BUDGET):
        # Every frame of the sequence: the page may scrub anywhere and add a temporal filter,
        # so W's frame map must cover the whole timeline.
        self.plan = plan_inputs(t0, t1, w, dataclasses.replace(options, frames=None))
        self.initial_chain = self.plan.chain
        self.loaders = cached_loaders(self.plan)
        self.save_path = Path(save_path)
        self.preview_width = int(preview_width)
        self.inputs = (t0, t1, w)
        self.command_prefix = command_prefix or f"bary-comp {t0} {t1} {w} -o out.mp4"
        self._views: OrderedDict = OrderedDict()
        self._sizes: dict = {}
        self._bytes = 0
        self._budget = view_budget
        self._lock = threading.Lock()
        self._save_lock = threading.Lock()

    # -- chains -------------------------------------------------------------------------------

    def parse_chain(self, text: str | None):
        """``text`` as a chain (None: the chain the tuner started with); RequestError if bad."""
        if text is None:
            return self.initial_chain
        try:
            return filters.parse(text)
        except filters.FilterError as exc:
            raise RequestError(str(exc)) from None

    def command(self, chain) -> str:
        """The render command line that gives this chain's look."""
        text = str(chain)
        return self.command_prefix + (f' -w "{text}"' if text else "")

    def frame_number(self, text: str | None) -> int:
        if text is None:
            return self.plan.frames[0]
        try:
            frame = int(text)
        except ValueError:
            raise RequestError(f"frame must be an integer, got {text!r}") from None
        if frame not in set(self.plan.frames):
            raise RequestError(f"frame {frame} is not in the sequence ({self.frames_text()})")
        return frame

    def frames_text(self) -> str:
        return format_frames(self.plan.frames)

    # -- rendering ----------------------------------------------------------------------------

    def renderer(self, chain):
        return FrameStages(dataclasses.replace(self.plan, chain=chain), loaders=self.loaders)

    def _compute(self, frame: int, chain) -> dict[str, np.ndarray]:
        renderer = self.renderer(chain)
        stages = renderer.stages(frame)
        return {view: display_uint8(renderer, stages[view]) for view in VIEWS}

    def views(self, frame: int, chain) -> dict[str, np.ndarray]:
        """Full-resolution 8-bit sRGB views of ``frame`` through ``chain`` (cached)."""
        key = (frame, str(chain))
        result, computed = compute_once(self._views, self._lock, key, lambda: self._compute(frame, chain))
        with self._lock:
            if not computed:
                if key in self._views:
                    self._views.move_to_end(key)
                return result
            size = sum(a.nbytes for a in result.values())
            self._sizes[key] = size
            self._bytes += size
            while self._bytes > self._budget and len(self._views) > 1:
                old, _ = self._views.popitem(last=False)
                self._bytes -= self._sizes.pop(old, 0)
        return result

    def render(self, frame: int, chain, view: str = "composite", full: bool = False, fmt: str = "png") -> bytes:
        """Encoded image bytes of one view (downscaled to the preview width unless ``full``)."""
        if view not in VIEWS:
            raise RequestError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        if fmt not in FORMATS:
            raise RequestError(f"format must be png or jpeg, got {fmt!r}")
        try:
            image = self.views(frame, chain)[view]
        except filters.FilterError as exc:
            raise RequestError(f"frame {frame}: {exc}") from None
        if not full:
            image = downscale(image, self.preview_width)
        if fmt == "png":
            return encode_png(image, level=1)
        import cv2

        ok, data = cv2.imencode(".jpg", np.ascontiguousarray(image[:, :, ::-1]), [cv2.IMWRITE_JPEG_QUALITY, 90])
        return data.tobytes()

    # -- API ----------------------------------------------------------------------------------

    def state(self) -> dict:
        plan = self.plan
        return {
            "version": __version__,
            "inputs": {label: ip.source.describe() for label, ip in plan.inputs.items()},
            "frames": list(plan.frames),
            "frame": plan.frames[0],
            "width": plan.width,
            "height": plan.height,
            "preview_width": self.preview_width,
            "blend_space": plan.options.blend_space,
            "working_space": str(plan.working),
            "chain": str(self.initial_chain),
            "filters": chain_json(self.initial_chain),
            "save_path": str(self.save_path),
            "command_prefix": self.command_prefix,
            "command": self.command(self.initial_chain),
            "presets": filters.describe_presets(),
        }

    def parsed(self, text: str) -> dict:
        chain = self.parse_chain(text)
        return {"chain": str(chain), "filters": chain_json(chain), "command": self.command(chain)}

    def save(self, text: str) -> dict:
        """Write the chain file (atomically); RequestError for a bad chain, BaryCompError if
        the file cannot be written."""
        chain = self.parse_chain(text)
        with self._save_lock:
            try:
                filters.save_chain(chain, self.save_path)
            except OSError as exc:
                raise BaryCompError(f"cannot write the chain file ({exc.strerror or exc})", path=self.save_path) from None
        return {"saved": str(self.save_path), "chain": str(chain), "command": self.command(chain),
                "chain_file_command": f"{self.command_prefix} --chain {shlex.quote(str(self.save_path))}"}


__all__ = ["TuneSession", "RequestError", "VIEWS", "FORMATS", "chain_json"]
