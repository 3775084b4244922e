"""Video output through PyAV (FFmpeg's libraries in process, no ffmpeg binary needed).

Frames come in as display-encoded float32 RGB in [0, 1]. Conversion to the codec's pixel format
(BT.709 Y'CbCr, limited range, or planar RGB for FFV1) is a pure function, so it runs in the
worker threads; the writer only encodes, in frame order. 4:2:0 and 4:2:2 formats need even
sizes: an odd width or height is padded by repeating the last column or row.
"""

from __future__ import annotations

import contextlib
import os
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from bary_comp.errors import RenderError, UsageError
from bary_comp.io.formats import CONTAINERS, extension_of
from bary_comp.io.tempfiles import done, temp_path_for


@dataclass(frozen=True)
class Codec:
    name: str  # what --codec takes
    encoder: str  # FFmpeg encoder
    pix_fmt: str
    alpha_pix_fmt: str | None = None
    options: tuple[tuple[str, str], ...] = ()
    quality_option: str | None = "crf"

    def pixel_format(self, has_alpha: bool) -> str:
        """The format frames are encoded in: with alpha only where the codec stores it."""
        return self.alpha_pix_fmt if (has_alpha and self.alpha_pix_fmt) else self.pix_fmt

    def keeps_alpha(self, has_alpha: bool) -> bool:
        return self.pixel_format(has_alpha) != self.pix_fmt


CODECS = {
    "h264": Codec("h264", "libx264", "yuv420p"),
    "h265": Codec("h265", "libx265", "yuv420p", options=(("x265-params", "log-level=error"),)),
    "prores": Codec("prores", "prores_ks", "yuv422p10le", options=(("profile", "3"),), quality_option=None),
    "prores4444": Codec(
        "prores4444", "prores_ks", "yuv444p10le", "yuva444p10le", options=(("profile", "4"),), quality_option=None
    ),
    "vp9": Codec("vp9", "libvpx-vp9", "yuv420p", options=(("b", "0"), ("row-mt", "1")), quality_option="crf"),
    # FFV1 takes 8-bit RGB packed (bgr0/bgra); 16-bit planar.
    "ffv1": Codec("ffv1", "ffv1", "bgr0", "bgra", options=(("level", "3"), ("slicecrc", "1")), quality_option=None),
}

# FFmpeg enum values (libavutil/pixfmt.h).
_PRIMARIES_BT709 = 1
_TRC_BT709, _TRC_GAMMA22, _TRC_SRGB = 1, 4, 13
_SPACE_RGB, _SPACE_BT709 = 0, 1
_RANGE_TV, _RANGE_PC = 1, 2

#: Transfer tag for the display an OCIO view encodes for; plain outputs are sRGB-encoded.
DISPLAY_TRANSFER = {
    "sRGB - Display": _TRC_SRGB,
    "Rec.1886 Rec.709 - Display": _TRC_BT709,
    "Gamma 2.2 Rec.709 - Display": _TRC_GAMMA22,
}

_KR, _KB = 0.2126, 0.0722
_KG = 1.0 - _KR - _KB


def choose_codec(path: str, codec: str | None) -> Codec:
    ext = extension_of(path)
    default, allowed = CONTAINERS[ext]
    name = codec or default
    if name not in CODECS:
        raise UsageError(f"--codec: unknown codec {name!r}; valid: {', '.join(CODECS)}")
    if name not in allowed:
        raise UsageError(f"--codec {name} cannot go in a {ext} file; {ext} takes: {', '.join(allowed)}")
    return CODECS[name]


def fps_fraction(fps: float) -> Fraction:
    if not (0 < fps <= 1000):
        raise UsageError(f"--fps must be in (0, 1000], got {fps}")
    for den in (1001, 1):
        num = fps * den
        if abs(num - round(num)) < 1e-3 * den:
            return Fraction(round(num), den)
    return Fraction(fps).limit_denominator(100000)


def _pad_even(rgb: np.ndarray, pad_w: bool, pad_h: bool) -> np.ndarray:
    h, w = rgb.shape[:2]
    extra_h = h % 2 if pad_h else 0
    extra_w = w % 2 if pad_w else 0
    if extra_h or extra_w:
        rgb = np.pad(rgb, ((0, extra_h), (0, extra_w), (0, 0)), mode="edge")
    return rgb


def encoded_size(width: int, height: int, codec: Codec) -> tuple[int, int]:
    sub_w = "420" in codec.pix_fmt or "422" in codec.pix_fmt
    sub_h = "420" in codec.pix_fmt
    return width + (width % 2 if sub_w else 0), height + (height % 2 if sub_h else 0)


def to_planes(rgb: np.ndarray, alpha: np.ndarray | None, pix_fmt: str) -> list[np.ndarray]:
    """Display-encoded RGB (float32 ``H x W x 3`` in [0, 1]) to the planes of ``pix_fmt``."""
    bits = 10 if "10" in pix_fmt else (16 if "16" in pix_fmt else 8)
    top = float(2**bits - 1)
    dtype = np.uint8 if bits == 8 else np.uint16
    rgb = np.clip(np.nan_to_num(rgb, nan=0.0), 0.0, 1.0)
    if pix_fmt in ("bgr0", "bgra"):
        a = np.ones(rgb.shape[:2], np.float32) if alpha is None else alpha[:, :, 0]
        packed = np.stack([rgb[:, :, 2], rgb[:, :, 1], rgb[:, :, 0], a], axis=2)
        return [np.rint(np.clip(packed, 0, 1) * top).astype(dtype).reshape(rgb.shape[0], -1)]
    if pix_fmt.startswith("gbr"):
        planes = [rgb[:, :, 1], rgb[:, :, 2], rgb[:, :, 0]]
        if alpha is not None and pix_fmt.startswith("gbra"):
            planes.append(alpha[:, :, 0])
        return [np.rint(np.clip(p, 0, 1) * top).astype(dtype) for p in planes]
    sub_w = "420" in pix_fmt or "422" in pix_fmt
    sub_h = "420" in pix_fmt
    rgb = _pad_even(rgb, sub_w, sub_h)
    scale = float(2 ** (bits - 8))
    r, g, b = rgb[:, :, 0], rgb[:, :, 1], rgb[:, :, 2]
    y = (_KR * r + _KG * g + _KB * b) * (219.0 * scale) + 16.0 * scale
    chroma_rgb = rgb
    if sub_w and sub_h:
        chroma_rgb = 0.25 * (rgb[0::2, 0::2] + rgb[1::2, 0::2] + rgb[0::2, 1::2] + rgb[1::2, 1::2])
    elif sub_w:
        chroma_rgb = 0.5 * (rgb[:, 0::2] + rgb[:, 1::2])
    cr_, cg_, cb_ = chroma_rgb[:, :, 0], chroma_rgb[:, :, 1], chroma_rgb[:, :, 2]
    luma = _KR * cr_ + _KG * cg_ + _KB * cb_
    cb = (cb_ - luma) * (224.0 * scale / (2 * (1 - _KB))) + 128.0 * scale
    cr = (cr_ - luma) * (224.0 * scale / (2 * (1 - _KR))) + 128.0 * scale
    planes = [y, cb, cr]
    if pix_fmt.startswith("yuva"):
        a = np.ones(y.shape, np.float32) if alpha is None else _pad_even(alpha, sub_w, sub_h)[:, :, 0]
        planes.append(np.clip(a, 0, 1) * top)
    return [np.rint(p).astype(dtype) for p in planes]


#: Pixel formats for which 8-bit sRGB codes go straight to planes (OpenCV, no float pass).
CODE_FORMATS = frozenset({"yuv420p", "bgr0", "bgra"})
_Y_ROW = np.array([[_KR, _KG, _KB, 0.0]]) * (219.0 / 255.0) + np.array([[0, 0, 0, 16.0]])
_CBCR_ROWS = np.array(
    [
        [-_KR / (2 * (1 - _KB)), -_KG / (2 * (1 - _KB)), 0.5, 0.0],
        [0.5, -_KG / (2 * (1 - _KR)), -_KB / (2 * (1 - _KR)), 0.0],
    ]
) * (224.0 / 255.0) + np.array([[0, 0, 0, 128.0], [0, 0, 0, 128.0]])


def planes_from_codes(codes: np.ndarray, alpha: np.ndarray | None, pix_fmt: str) -> list[np.ndarray]:
    """8-bit sRGB codes (``H x W x 3`` uint8) to the planes of an 8-bit ``pix_fmt``.

    The same BT.709 limited-range conversion as :func:`to_planes`, from codes, as FFmpeg's own
    conversion starts from 8-bit RGB.
    """
    import cv2

    if pix_fmt in ("bgr0", "bgra"):
        packed = cv2.cvtColor(codes, cv2.COLOR_RGB2BGRA)
        if alpha is not None and pix_fmt == "bgra":
            packed[:, :, 3] = alpha[:, :, 0]
        return [packed.reshape(codes.shape[0], -1)]
    if pix_fmt != "yuv420p":
        raise ValueError(f"no code path for {pix_fmt}")
    codes = _pad_even(codes, True, True)
    h, w = codes.shape[:2]
    y = cv2.transform(codes, _Y_ROW)
    chroma = cv2.transform(cv2.resize(codes, (w // 2, h // 2), interpolation=cv2.INTER_AREA), _CBCR_ROWS)
    return [y, chroma[:, :, 0], chroma[:, :, 1]]


class VideoWriter:
    """Streams frames into a video file, written under a temporary name and renamed on close.

    Use as a context manager: leaving it through an exception removes the unfinished file.
    """

    def __init__(
        self,
        path: str,
        *,
        width: int,
        height: int,
        fps: float,
        codec: Codec,
        crf: int | None,
        preset: str | None,
        has_alpha: bool,
        transfer: int = _TRC_SRGB,
        metadata: dict[str, str] | None = None,
        threads: int = 0,
        lookahead_frames: int | None = None,
    ):
        import av

        self.path = path
        self.codec = codec
        self.pix_fmt = codec.pixel_format(has_alpha)
        self.width, self.height = encoded_size(width, height, codec)
        self._tmp = temp_path_for(path)
        self.frames_written = 0
        try:
            # mp4 and mov keep tags other than their own (the recipe) only with this flag.
            mov = path.lower().endswith((".mp4", ".mov"))
            self._container = av.open(self._tmp, mode="w", options={"movflags": "use_metadata_tags"} if mov else {})
        except (OSError, av.FFmpegError) as exc:
            done(self._tmp)
            raise RenderError(f"cannot create the video file ({exc})", path=path) from None
        try:
            options = dict(codec.options)
            if crf is not None and codec.quality_option:
                options[codec.quality_option] = str(crf)
            if preset and codec.encoder in ("libx264", "libx265"):
                options["preset"] = preset
            # x264's lookahead holds that many frames (at 4K about 12 MB each, with its analysis).
            if lookahead_frames is not None and codec.encoder == "libx264":
                options["rc-lookahead"] = str(lookahead_frames)
            elif lookahead_frames is not None and codec.encoder == "libx265":
                params = [p for p in options.get("x265-params", "").split(":") if p]
                options["x265-params"] = ":".join([*params, f"rc-lookahead={lookahead_frames}"])
            stream = self._container.add_stream(codec.encoder, rate=fps_fraction(fps), options=options)
            if not isinstance(stream, av.VideoStream):
                raise TypeError(f"{codec.encoder} is not a video encoder")
            stream.width, stream.height = self.width, self.height
            stream.pix_fmt = self.pix_fmt
            if codec.encoder == "libx265" and path.lower().endswith((".mp4", ".mov")):
                stream.codec_tag = "hvc1"
            ctx = stream.codec_context
            ctx.thread_count = threads
            rgb = self.pix_fmt.startswith(("gbr", "bgr"))
            ctx.color_primaries = _PRIMARIES_BT709
            ctx.color_trc = transfer
            ctx.colorspace = _SPACE_RGB if rgb else _SPACE_BT709
            ctx.color_range = _RANGE_PC if rgb else _RANGE_TV
            for key, value in (metadata or {}).items():
                self._container.metadata[key] = value
            self._stream = stream
            self._time_base = Fraction(1) / fps_fraction(fps)
        except Exception as exc:
            self.discard()
            raise RenderError(f"cannot set up the {codec.name} encoder ({exc})", path=path) from None

    def write_planes(self, planes: list[np.ndarray]) -> None:
        import av

        frame = av.VideoFrame(self.width, self.height, self.pix_fmt)
        for plane, data in zip(frame.planes, planes):
            itemsize = data.dtype.itemsize
            # VideoPlane has the buffer protocol; its stub does not say so
            buffer = np.frombuffer(plane, dtype=data.dtype)  # type: ignore[call-overload]
            view = buffer.reshape(-1, plane.line_size // itemsize)
            view[: data.shape[0], : data.shape[1]] = data
        frame.pts = self.frames_written
        frame.time_base = self._time_base
        stream = self._stream
        frame.color_primaries = stream.codec_context.color_primaries
        frame.color_trc = stream.codec_context.color_trc
        frame.colorspace = stream.codec_context.colorspace
        frame.color_range = stream.codec_context.color_range
        try:
            for packet in stream.encode(frame):
                self._container.mux(packet)
        except (OSError, av.FFmpegError) as exc:
            raise RenderError(f"encoding frame {self.frames_written} failed ({exc})", path=self.path) from None
        self.frames_written += 1

    def close(self) -> None:
        import av

        try:
            for packet in self._stream.encode(None):
                self._container.mux(packet)
            self._container.close()
        except (OSError, av.FFmpegError) as exc:
            self.discard()
            raise RenderError(f"finishing the video failed ({exc})", path=self.path) from None
        os.replace(self._tmp, self.path)
        done(self._tmp)

    def discard(self) -> None:
        """Close the file and remove it: nothing half-written stays."""
        with contextlib.suppress(Exception):  # the file is removed whatever state the muxer is in
            self._container.close()
        done(self._tmp)

    def __enter__(self) -> VideoWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.discard()
