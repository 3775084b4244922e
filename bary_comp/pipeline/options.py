"""Every setting of a render, shared by the command line and the Python API."""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass

from bary_comp.filters import Chain, Filter
from bary_comp.settings import DEFAULT_MAX_PIXELS, BlendSpace, ExrCompression, ExrType, Missing, WeightPolicy

#: A W chain as the API takes it (plan.as_chain makes a Chain of it).
ChainLike = Chain | str | Sequence[Filter] | None


@dataclass(frozen=True)
class RenderOptions:
    """Settings of one render; the defaults are those of the command line."""

    frames: str | Sequence[int] | None = None
    missing: Missing | str = Missing.error
    t0_layer: str | None = None
    t1_layer: str | None = None
    w_layer: str | None = None
    t0_colorspace: str | None = None
    t1_colorspace: str | None = None
    w_colorspace: str | None = None
    ocio: str | None = None
    blend_space: BlendSpace | str = BlendSpace.linear
    working_space: str | None = None
    clamp_w: bool = True
    weights: WeightPolicy | str = WeightPolicy.normalize  # several lights: where a channel's weights sum past 1
    display: str | None = None
    view: str | None = None
    chain: ChainLike = None
    exr_type: ExrType | str = ExrType.half
    exr_compression: ExrCompression | str = ExrCompression.zip
    bit_depth: int | None = None  # 8 or 16 for PNG/TIFF/DPX/video; 32 for float TIFF
    png_compression: int = 1
    jpeg_quality: int = 95
    fps: float | None = None
    crf: int | None = 18
    codec: str | None = None
    encoder_preset: str = "medium"
    encoder_threads: int = 0  # the video encoder's threads; 0: its own choice (x264: 1.5 per core)
    encoder_lookahead_frames: int | None = None  # x264/x265 rc-lookahead; None: the preset's (medium: 40)
    jobs: int = 0  # 0: one per core
    overwrite: bool = False
    skip_existing: bool = False
    max_pixels: int = DEFAULT_MAX_PIXELS
    video_start: int | None = None  # frame number of a video input's first frame
    video_fps: float | None = None  # a fixed rate for video inputs (numbers a variable-rate video in order)

    @property
    def workers(self) -> int:
        return self.jobs if self.jobs > 0 else max(1, os.cpu_count() or 1)
