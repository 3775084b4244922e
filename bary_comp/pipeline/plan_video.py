"""The pre-flight's part for video inputs: read their headers and number their frames.

A video's first frame is frame ``--video-start``; by default the first frame of the image
sequences among the inputs (a ProRes T1 lines up with a PNG W sequence at 1001), else 1. Frames
past either end of a video follow ``--missing``: an error, the nearest end frame held, or black.
"""

from __future__ import annotations

from dataclasses import replace

from bary_comp.errors import BaryCompError, InputError, UsageError
from bary_comp.io.sequence import MAX_FRAME, Source, format_frames
from bary_comp.io.video_probe import VideoProps, read_video_props


def number_videos(sources: dict[str, Source], options, problems) -> dict[str, VideoProps]:
    """Read each video input's header and give it frame numbers (``sources`` is updated)."""
    if options.video_fps is not None and not (0 < options.video_fps <= 1000):
        raise UsageError(f"--video-fps must be in (0, 1000], got {options.video_fps}")
    found: dict[str, VideoProps] = {}
    for label, src in sources.items():
        if not src.is_video:
            continue
        try:
            found[label] = read_video_input(src, options)
        except BaryCompError as exc:
            problems.add(exc)
    start = video_start(sources, options)
    for label, props in found.items():
        last = start + props.frame_count - 1
        if start < -MAX_FRAME or last > MAX_FRAME:
            raise UsageError(f"--video-start: frame numbers must be within +/-{MAX_FRAME}")
        sources[label] = replace(sources[label], frames=tuple(range(start, last + 1)))
    return found


def read_video_input(src: Source, options) -> VideoProps:
    """A video input's header; its errors name the input (``T1: ...``)."""
    assert src.video_path is not None, "a video input"
    try:
        return read_video_props(src.video_path, max_pixels=options.max_pixels, video_fps=options.video_fps)
    except BaryCompError as exc:
        exc.message = f"{src.label}: {exc.message}"
        raise


def video_start(sources: dict[str, Source], options) -> int:
    """The frame number of the videos' first frames."""
    if options.video_start is not None:
        return options.video_start
    firsts = [s.frames[0] for s in sources.values() if not s.is_still and not s.is_video and s.frames]
    return min(firsts) if firsts else 1


def map_video_frames(src: Source, needed: tuple[int, ...], missing: str, problems) -> dict[int, int | None]:
    """Video frame index for each needed frame; frames past the video's ends follow ``missing``."""
    if not src.frames:
        return {}
    first, last = src.frames[0], src.frames[-1]
    mapping: dict[int, int | None] = {}
    outside = []
    for frame in needed:
        if first <= frame <= last:
            mapping[frame] = frame - first
        elif missing == "error":
            outside.append(frame)
        elif missing == "hold":
            mapping[frame] = 0 if frame < first else last - first
        else:
            mapping[frame] = None
    if outside:
        problems.add(
            InputError(
                f"{src.label}: the video's {len(src.frames)} frames are frames {format_frames(src.frames)}; it lacks frames "
                f"{format_frames(outside)} (set --video-start, or --missing hold or --missing black)",
                path=src.video_path,
            )
        )
    return mapping
