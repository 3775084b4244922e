"""One input of a render as the pre-flight found it: its files, frame by frame, channels and colour."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

from bary_comp.colour.convert import Conversion
from bary_comp.colour.spaces import SpaceChoice
from bary_comp.io.channels import Selection
from bary_comp.io.probe import ImageProps
from bary_comp.io.sequence import Source
from bary_comp.pipeline.inputs import Role


@dataclass(frozen=True)
class InputPlan:
    """One input over the render: which file each frame reads, its channels and colour."""

    label: str
    role: Role
    source: Source
    frame_map: Mapping[int, int | None]  # timeline frame -> source frame (None: black)
    props: Mapping[int, ImageProps]  # source frame (or 0 for a still) -> header
    selection: Mapping[int, Selection]
    space: SpaceChoice
    to_working: Conversion
    colour_channels: int
    has_alpha: bool

    def source_frame(self, frame: int) -> int | None:
        if self.source.is_still:
            return 0
        return self.frame_map[frame]
