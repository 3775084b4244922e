"""Video inputs: what a video file holds, read in the pre-flight (packets demuxed, one frame decoded).

The pre-flight demuxes every packet of the video stream (reading the file, decoding nothing) to
know the frame count, each frame's timestamp and the key frames, so that a render can seek to
any frame exactly and a truncated file is found before frame one. It decodes the first frame to
know that the codec and pixel format can be read and which colour tags the decoder reports.

Colour tags, as FFmpeg's decoders report them, and what an untagged stream is taken as (FFmpeg's
own conventions, those of its ``swscale`` YUV->RGB conversion):

- matrix: BT.709, BT.601 (``bt470bg``, ``smpte170m``), SMPTE 240M, FCC, BT.2020 NCL; untagged:
  BT.601 (``swscale``'s default, whatever the size);
- range: limited or full; untagged: limited, except FFmpeg's JPEG formats (``yuvj*``), full; RGB
  formats are full range;
- transfer: sRGB, BT.709 (also ``smpte170m``, ``bt2020-10/12``, the same curve) and untagged
  streams are display-referred and decoded like a PNG (sRGB); ``linear`` is scene-linear
  Rec.709; other transfers (PQ, HLG, gamma 2.2/2.8) need ``--*-colorspace``;
- primaries: BT.709, BT.601 and untagged are taken as Rec.709 (FFmpeg converts no primaries
  either); others (BT.2020, P3) need ``--*-colorspace``.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from fractions import Fraction

from bary_comp.colour.config import LINEAR_REC709, SRGB
from bary_comp.errors import InputError
from bary_comp.io.probe import ImageProps, Part
from bary_comp.io.yuv import supported

#: File extensions read as video inputs.
# FFmpeg's enum values (libavutil/pixfmt.h) and their names.
_MATRIX_NAMES = {
    0: "rgb",
    1: "bt709",
    2: "unspecified",
    4: "fcc",
    5: "bt470bg",
    6: "smpte170m",
    7: "smpte240m",
    8: "ycgco",
    9: "bt2020nc",
    10: "bt2020c",
    11: "smpte2085",
    14: "ictcp",
}
_MATRIX_KIND = {1: "bt709", 4: "fcc", 5: "bt601", 6: "bt601", 7: "smpte240m", 9: "bt2020nc"}
_TRC_NAMES = {
    1: "bt709",
    2: "unspecified",
    4: "gamma22",
    5: "gamma28",
    6: "smpte170m",
    7: "smpte240m",
    8: "linear",
    13: "iec61966-2-1 (sRGB)",
    14: "bt2020-10",
    15: "bt2020-12",
    16: "smpte2084 (PQ)",
    18: "arib-std-b67 (HLG)",
}
_TRC_DISPLAY = {1, 6, 13, 14, 15}  # the sRGB and BT.709 curves: the display-referred path
_TRC_LINEAR = 8
_PRIMARY_NAMES = {
    1: "bt709",
    2: "unspecified",
    4: "bt470m",
    5: "bt470bg",
    6: "smpte170m",
    7: "smpte240m",
    9: "bt2020",
    11: "smpte431 (DCI-P3)",
    12: "smpte432 (Display P3)",
}
_PRIMARIES_709 = {1, 5, 6}
_RANGE_LIMITED, _RANGE_FULL = 1, 2


@dataclass(frozen=True)
class VideoProps(ImageProps):
    """The header of a video input: an image header (every frame alike) and the stream's layout."""

    codec: str = ""
    pixel_format: str = ""
    stream_index: int = 0
    time_base: Fraction = Fraction(1)
    frame_pts: tuple[int, ...] = ()  # each frame's timestamp, in presentation order
    key_frames: tuple[int, ...] = ()  # indices of the frames a decoder can start at
    matrix: str = "bt709"  # a key of yuv.MATRICES ("rgb" for RGB formats)
    full_range: bool = False
    colour_notes: tuple[str, ...] = ()  # what the tags say and what is assumed, for inspect
    colour_problem: str | None = None  # why no colour space follows from the tags
    rate_note: str = ""

    @property
    def frame_count(self) -> int:
        return len(self.frame_pts)


def _open(path: str):
    import av

    try:
        container = av.open(path)
    except (av.FFmpegError, OSError) as exc:
        raise InputError(f"not a readable video ({av_error_text(exc)})", path=path) from None
    if not container.streams.video:
        container.close()
        raise InputError("the file holds no video stream", path=path)
    return container


def container_tags(path: str) -> dict[str, str]:
    """A video file's container tags (title, comment, ...), their names in lower case
    (Matroska stores them in capitals)."""
    container = _open(path)
    try:
        return {name.lower(): value for name, value in container.metadata.items()}
    finally:
        container.close()


def av_error_text(exc: BaseException) -> str:
    """FFmpeg's words for an error, without PyAV's errno and function name."""
    return str(getattr(exc, "strerror", None) or exc).strip() or type(exc).__name__


def _packets(path: str, container, stream) -> tuple[list[int], set[int]]:
    """Timestamps of the stream's packets, and those of its key frames."""
    import av

    pts: list[int] = []
    keys: set[int] = set()
    try:
        for packet in container.demux(stream):
            if packet.size == 0 or packet.is_discard:
                continue
            if packet.pts is None:
                raise InputError(
                    f"packet {len(pts)} of the video has no timestamp; remux it (e.g. ffmpeg -i IN -c copy OUT.mkv)",
                    path=path,
                )
            pts.append(packet.pts)
            if packet.is_keyframe:
                keys.add(packet.pts)
    except av.FFmpegError as exc:
        raise InputError(f"the video is damaged after {len(pts)} frames ({av_error_text(exc)})", path=path) from None
    return pts, keys


def _first_frame(path: str, container, stream):
    import av

    container.seek(0, stream=stream, backward=True)
    try:
        for frame in container.decode(stream):
            return frame
    except av.FFmpegError as exc:
        raise InputError(f"cannot decode the first frame of the video ({av_error_text(exc)})", path=path) from None
    raise InputError("no frame of the video can be decoded", path=path)


def _rate(path: str, pts: list[int], time_base: Fraction, stream, video_fps: float | None) -> tuple[float | None, str]:
    """The frame rate, or InputError for a variable rate without ``--video-fps``."""
    if video_fps is not None:
        return video_fps, f"{video_fps:g} fps (--video-fps; frames numbered in order)"
    stated = stream.average_rate or stream.guessed_rate
    if len(pts) < 2:
        return (float(stated) if stated else None), "one frame"
    span = pts[-1] - pts[0]
    step = Fraction(span, len(pts) - 1)
    # A constant rate puts every timestamp within a tick of a straight line (containers round
    # timestamps to their time base: 24 fps in milliseconds is 42, 41, 42, ... ms apart).
    off = max(abs(p - (pts[0] + i * step)) for i, p in enumerate(pts))
    if step == 0 or off > 1:
        gaps = [b - a for a, b in zip(pts, pts[1:])]
        raise InputError(
            f"the video has a variable frame rate (frames {float(min(gaps) * time_base) * 1000:.1f} to "
            f"{float(max(gaps) * time_base) * 1000:.1f} ms apart); give --video-fps to number its frames in "
            "order at a fixed rate",
            path=path,
        )
    measured = 1.0 / float(step * time_base)
    if stated and abs(float(stated) - measured) <= 0.01 * measured:
        return float(stated), f"{float(stated):g} fps (constant)"
    return measured, f"{measured:g} fps (constant, from the timestamps)"


def _tag(frame_value, stream_value) -> int:
    """The frame's tag, else the container's (an MP4 'colr' box), else unspecified (2); 0 is
    reserved (or RGB, which only RGB pixel formats are) and counts as unspecified."""
    for value in (frame_value, stream_value):
        if value is not None and int(value) not in (0, 2):
            return int(value)
    return 2


def _colour(
    path: str, frame, ctx, rgb_format: bool, jpeg_format: bool, grey: bool
) -> tuple[str, bool, str | None, tuple[str, ...], str | None]:
    """(matrix, full range, OCIO space, notes, problem) from the decoded frame's tags."""
    notes = []
    if rgb_format:
        matrix, full = "rgb", True
        notes.append("RGB pixels (no matrix, full range)")
    else:
        tag = _tag(frame.colorspace, ctx.colorspace)
        if grey:
            matrix = "bt601"  # unused: grey is Y' alone
            notes.append("grey pixels (Y' alone, no matrix)")
        elif tag in _MATRIX_KIND:
            matrix = _MATRIX_KIND[tag]
            notes.append(f"matrix {_MATRIX_NAMES[tag]} (tagged)")
        elif tag == 2:
            matrix = "bt601"
            notes.append("matrix bt601 (untagged: FFmpeg's default)")
        else:
            raise InputError(f"the video's matrix {_MATRIX_NAMES.get(tag, tag)} is not supported", path=path)
        rng = int(frame.color_range or ctx.color_range or 0)
        if rng in (_RANGE_LIMITED, _RANGE_FULL):
            full = rng == _RANGE_FULL
            notes.append(f"range {'full' if full else 'limited'} (tagged)")
        else:
            full = jpeg_format
            notes.append(
                f"range {'full' if full else 'limited'} (untagged: FFmpeg's default for "
                f"{'its yuvj formats' if full else 'Y′CbCr'})"
            )
    trc = _tag(frame.color_trc, ctx.color_trc)
    primaries = _tag(frame.color_primaries, ctx.color_primaries)
    problem = None
    space = None
    if primaries in _PRIMARIES_709 or primaries == 2:
        how = "tagged" if primaries != 2 else "untagged"
        notes.append(f"primaries {_PRIMARY_NAMES[primaries]} ({how}: taken as Rec.709)")
    else:
        problem = f"the video's primaries {_PRIMARY_NAMES.get(primaries, primaries)} are not supported"
    if trc in _TRC_DISPLAY or trc == 2:
        space = SRGB
        how = "tagged" if trc != 2 else "untagged"
        notes.append(f"transfer {_TRC_NAMES[trc]} ({how}: display-referred, decoded as sRGB like a PNG)")
    elif trc == _TRC_LINEAR:
        space = LINEAR_REC709
        notes.append("transfer linear (tagged: scene-linear)")
    else:
        problem = problem or f"the video's transfer {_TRC_NAMES.get(trc, trc)} is not supported"
    return matrix, full, None if problem else space, tuple(notes), problem


def _truncated(path: str, stream, container, pts: list[int], fps: float | None) -> None:
    """Compare the frames found with what the header promises (MP4/MOV: a frame count;
    Matroska/WebM: a duration)."""
    stated = int(stream.frames or 0)
    if stated and stated != len(pts):
        raise InputError(
            f"the video is truncated or damaged: its header says {stated} frames, {len(pts)} can be read", path=path
        )
    if not stated and container.duration and fps:
        expected = container.duration / 1_000_000 * fps
        if len(pts) + 1.5 < expected:
            raise InputError(
                f"the video is truncated or damaged: its header says {container.duration / 1e6:.3f} s "
                f"(about {round(expected)} frames), {len(pts)} frames can be read",
                path=path,
            )


def read_video_props(path: str, *, max_pixels: int, video_fps: float | None = None) -> VideoProps:
    """The header of a video input; InputError naming the file when it cannot be used."""
    if not os.path.exists(path):
        raise InputError("file not found", path=path)
    if os.path.getsize(path) == 0:
        raise InputError("file is empty", path=path)
    container = _open(path)
    try:
        stream = container.streams.video[0]
        ctx = stream.codec_context
        width, height = int(ctx.width or 0), int(ctx.height or 0)
        if width <= 0 or height <= 0:
            raise InputError(f"the video's codec {ctx.name or 'unknown'} cannot be read (no picture size)", path=path)
        if width * height > max_pixels:
            raise InputError(
                f"video of {width}x{height} pixels is over the limit of {max_pixels} pixels (--max-pixels)", path=path
            )
        time_base = Fraction(stream.time_base.numerator, stream.time_base.denominator)
        pts, keys = _packets(path, container, stream)
        if not pts:
            raise InputError("the video holds no frame that can be read (a truncated or damaged file?)", path=path)
        frame = _first_frame(path, container, stream)
        fmt = frame.format.name
        if not supported(fmt):
            raise InputError(f"the video's pixel format {fmt} is not supported", path=path)
        if (frame.width, frame.height) != (width, height):
            raise InputError(
                f"the video's frames are {frame.width}x{frame.height}, its header says {width}x{height}", path=path
            )
        order = sorted(pts)
        if len(set(order)) != len(order):
            raise InputError("two frames of the video have the same timestamp; remux it", path=path)
        fps, rate_note = _rate(path, order, time_base, stream, video_fps)
        if video_fps is None:
            _truncated(path, stream, container, order, fps)
        grey = len(frame.format.components) == 1
        matrix, full, space, notes, problem = _colour(
            path, frame, ctx, fmt.startswith("gbr") or frame.format.is_rgb, fmt.startswith("yuvj"), grey
        )
        bits = max(c.bits for c in frame.format.components)
        alpha = any(c.is_alpha for c in frame.format.components)
        channels = ("Y",) if grey else ("R", "G", "B", "A") if alpha else ("R", "G", "B")
        window = (0, 0, width, height)
        index = {p: i for i, p in enumerate(order)}
        return VideoProps(
            path=path,
            format_name=ctx.name,
            parts=(Part(0, "", channels, ("float",) * len(channels), False, window, window),),
            colorspace=space,
            chromaticities=None,
            fps=fps,
            bits_per_sample=bits,
            attributes=(),
            codec=ctx.name,
            pixel_format=fmt,
            stream_index=stream.index,
            time_base=time_base,
            frame_pts=tuple(order),
            key_frames=tuple(sorted(index[p] for p in keys)),
            matrix=matrix,
            full_range=full,
            colour_notes=notes,
            colour_problem=problem,
            rate_note=rate_note,
        )
    finally:
        container.close()
