"""What a render writes: image files by pattern or a video, with their encoding and safety checks.

EXR, HDR and float TIFF are written scene-linear in the working space's primaries; PNG, JPEG,
integer TIFF, DPX and video are written sRGB-encoded (or through ``--display/--view``).
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from bary_comp.colour.config import LINEAR_REC709, SRGB, ColourConfig
from bary_comp.colour.convert import Conversion, conversion, display_view_kernel
from bary_comp.colour.file_primaries import FilePrimaries
from bary_comp.colour.spaces import SpaceChoice, linear_counterpart
from bary_comp.colour.transfer import linear_to_srgb
from bary_comp.errors import UsageError
from bary_comp.io.formats import is_video_name
from bary_comp.io.output_safety import check_outputs
from bary_comp.io.probe import ImageProps
from bary_comp.io.sequence import FramePattern, output_pattern
from bary_comp.io.video_write import DISPLAY_TRANSFER, Codec, choose_codec, fps_fraction
from bary_comp.io.write import FileFormat
from bary_comp.pipeline.input_plan import InputPlan
from bary_comp.pipeline.inputs import Role
from bary_comp.pipeline.options import RenderOptions
from bary_comp.settings import ExrCompression
from bary_comp.version import __version__

_LINEAR_FORMATS = {".exr", ".hdr"}
_IMAGE_FORMATS = {".exr", ".hdr", ".png", ".tif", ".tiff", ".jpg", ".jpeg", ".dpx"}
# T1 metadata not carried over: it describes T1's file, not the composite.
_DROP_PREFIXES = (
    "oiio:",
    "openexr:",
    "png:",
    "tiff:",
    "jpeg:",
    "dpx:",
    "exif:",
    "Exif:",
    "IPTC:",
    "ICCProfile",
    "cryptomatte/",  # Cryptomatte's manifests describe channels the composite does not have
    "bary-comp:",  # a T1 rendered by bary-comp records its own inputs and recipe
)
_DROP_NAMES = {
    "compression",
    "planarconfig",
    "Orientation",
    "chromaticities",
    "name",
    "FramesPerSecond",
    "XResolution",
    "YResolution",
    "ResolutionUnit",
    "DateTime",
    "Software",
    "ImageDescription",
    "screenWindowCenter",
    "screenWindowWidth",
    "PixelAspectRatio",
    "worldToCamera",
    "worldToNDC",
    # A tiled texture's ("Plain Texture" makes OIIO write MIP levels); Blender's mark of a
    # multilayer file, which the composite's one layer is not.
    "textureformat",
    "wrapmodes",
    "BlenderMultiChannel",
}


# Colour is stored as computed: OIIO must not un-premultiply it on write.
_STRAIGHT = ("oiio:UnassociatedAlpha", 1)


@dataclass(frozen=True)
class OutputPlan:
    spec: str
    is_video: bool
    pattern: FramePattern | None  # image sequences; None for one file or a video
    extension: str
    linear: bool  # scene-linear float output, else display-encoded
    space: str  # colour space name written to the file's metadata
    from_working: Callable[[np.ndarray], np.ndarray] | Conversion
    fast_srgb8: bool  # linear Rec.709 working space to 8-bit sRGB: one fused kernel
    file_format: FileFormat | None
    bit_depth: int
    codec: Codec | None
    fps: float
    transfer: int
    metadata: tuple[tuple[str, object], ...]
    existing: tuple[str, ...]  # outputs that exist already (kept with --skip-existing)
    # Where the top-left pixel lies: EXR keeps the inputs' display window (and writes its data
    # window the same); other formats store no origin and hold the display window's pixels.
    origin: tuple[int, int] = (0, 0)

    def path(self, frame: int) -> str:
        if self.pattern is None:
            return self.spec
        return self.pattern.path(frame)


def _bit_depth(ext: str, opts: RenderOptions) -> int:
    depth = opts.bit_depth
    if ext in _LINEAR_FORMATS:
        if depth is not None:
            raise UsageError(f"--bit-depth does not apply to {ext} (use --exr-type for EXR)")
        return 32
    allowed = {
        ".png": (8, 16),
        ".tif": (8, 16, 32),
        ".tiff": (8, 16, 32),
        ".jpg": (8,),
        ".jpeg": (8,),
        ".dpx": (8, 10, 12, 16),
    }.get(ext, (8, 16))
    default = 10 if ext == ".dpx" else 8
    if depth is None:
        return default
    if depth not in allowed:
        raise UsageError(f"--bit-depth {depth} is not available for {ext}; choose from {', '.join(map(str, allowed))}")
    return depth


def _file_format(ext: str, depth: int, opts: RenderOptions, srgb: bool) -> FileFormat:
    if ext == ".exr":
        if opts.exr_compression not in set(ExrCompression):
            raise UsageError(f"--exr-compression: unknown {opts.exr_compression!r}; valid: {', '.join(ExrCompression)}")
        return FileFormat(opts.exr_type, (("compression", opts.exr_compression),))
    if ext == ".hdr":
        return FileFormat("float")
    if ext == ".png":
        if not 0 <= opts.png_compression <= 9:
            raise UsageError(f"--png-compression must be 0-9, got {opts.png_compression}")
        # SUB prediction and a low deflate level (ISA-L): a tenth of the CPU of libpng at zlib 6.
        return FileFormat(
            "uint8" if depth == 8 else "uint16",
            (("png:compressionLevel", opts.png_compression), ("png:sRGB", int(srgb))),
        )
    if ext in (".tif", ".tiff"):
        pixel = {8: "uint8", 16: "uint16", 32: "float"}[depth]
        # OIIO writes an Exif directory, which libtiff fails to write empty: only sRGB outputs
        # have an Exif tag (ColorSpace); float and display/view TIFFs are written without one.
        return FileFormat(pixel, (("compression", "zip"), _STRAIGHT, ("tiff:write_exif", int(srgb))))
    if ext in (".jpg", ".jpeg"):
        if not 1 <= opts.jpeg_quality <= 100:
            raise UsageError(f"--jpeg-quality must be 1-100, got {opts.jpeg_quality}")
        return FileFormat("uint8", (("Compression", f"jpeg:{opts.jpeg_quality}"),))
    if ext == ".dpx":
        return FileFormat("uint8" if depth == 8 else "uint16", (("oiio:BitsPerSample", depth),))
    raise UsageError(f"-o: unsupported output type {ext}")


def carried_metadata(t1: ImageProps) -> tuple[tuple[str, object], ...]:
    """T1's metadata for the composite of the same frame, and a DateTime taken from T1 (its
    own, else its file's time), so that the same inputs always give the same bytes."""
    kept = [(n, v) for n, v in t1.attributes if n not in _DROP_NAMES and not n.startswith(_DROP_PREFIXES)]
    stamp = dict(t1.attributes).get("DateTime")
    if not isinstance(stamp, str) or not stamp:
        try:
            stamp = time.strftime("%Y:%m:%d %H:%M:%S", time.gmtime(os.stat(t1.path).st_mtime))
        except OSError:
            stamp = ""
    kept.append(("DateTime", stamp))
    return tuple(kept)


def plan_output(
    spec: str,
    frames: tuple[int, ...],
    width: int,
    height: int,
    inputs: Mapping[str, InputPlan],
    working: SpaceChoice,
    cfg: ColourConfig,
    opts: RenderOptions,
    input_paths: list[str],
    directory_inputs: list[str],
    *,
    origin: tuple[int, int] = (0, 0),
) -> OutputPlan:
    ext = os.path.splitext(spec)[1].lower()
    video = is_video_name(spec)
    if not video and ext not in _IMAGE_FORMATS:
        raise UsageError(
            f"-o: unsupported output type {ext or '(no extension)'}; images: "
            f"{', '.join(sorted(_IMAGE_FORMATS))}; video: .mp4, .mov, .webm, .mkv"
        )
    pattern = None if video else output_pattern(spec, frames)
    depth = _bit_depth(ext, opts)
    if (opts.display is None) != (opts.view is None):
        raise UsageError("--display and --view go together")
    tiff_float = ext in (".tif", ".tiff") and depth == 32
    linear = ext in _LINEAR_FORMATS or tiff_float
    fast = False
    transfer = 13
    if linear:
        space = linear_counterpart(working.name, cfg)
        if ext != ".exr" and FilePrimaries.parse(space):  # only EXR can say which primaries these are
            space = LINEAR_REC709
        from_working: Callable | Conversion = conversion(cfg, working.name, space)
    elif opts.display:
        lin = linear_counterpart(working.name, cfg)
        to_lin = conversion(cfg, working.name, lin)
        view = display_view_kernel(cfg, lin, opts.display, opts.view)
        from_working = lambda a: view(to_lin(a))  # noqa: E731
        space = f"{opts.display} / {opts.view}"
        transfer = DISPLAY_TRANSFER.get(opts.display, 13)
    else:
        space = SRGB
        from_working = conversion(cfg, working.name, SRGB)
        fast = depth == 8 and from_working.kernel is linear_to_srgb
    codec = None
    if video:
        codec = choose_codec(spec, opts.codec)
        if opts.crf is not None and not (0 <= opts.crf <= 63):
            raise UsageError(f"--crf must be 0-63, got {opts.crf}")
        if depth not in (8, 16) and codec.name == "ffv1":
            raise UsageError("--bit-depth for ffv1 is 8 or 16")
        if codec.name == "ffv1" and depth == 16:
            codec = Codec("ffv1", "ffv1", "gbrp16le", "gbrap16le", codec.options, None)
    fps = frame_rate(inputs, opts)
    if not (0 < fps <= 1000):
        raise UsageError(f"--fps must be in (0, 1000], got {fps}")
    metadata: tuple[tuple[str, object], ...] = (
        ("Software", f"bary-comp {__version__}"),
        ("bary-comp:version", __version__),
        *((f"bary-comp:{label}", p.source.describe()) for label, p in inputs.items()),
        ("bary-comp:working_space", working.name),
        ("oiio:ColorSpace", space),
    )
    if ext == ".exr":
        metadata += (("FramesPerSecond", _rational(fps)),)
        # Readers that do not know OCIO names (Nuke, OpenEXR's own tools) take an EXR without
        # chromaticities as Rec.709: say the primaries whenever they are others.
        primaries = cfg.exact_chromaticities(space) if linear else None
        rec709 = cfg.chromaticities(LINEAR_REC709)
        if primaries is not None and tuple(round(c, 4) for c in primaries) != rec709:
            metadata += (("chromaticities", primaries),)
    paths = [spec] if pattern is None else [pattern.path(f) for f in frames]
    check_outputs(
        paths,
        input_paths,
        directory_inputs,
        replace=opts.overwrite or opts.skip_existing,
        example="c.####.exr",
        keep_option=True,
    )
    existing = tuple(p for p in paths if os.path.lexists(p))
    return OutputPlan(
        spec=spec,
        is_video=video,
        pattern=pattern,
        extension=ext,
        linear=linear,
        space=space,
        from_working=from_working,
        fast_srgb8=fast,
        file_format=None if video else _file_format(ext, depth, opts, space == SRGB),
        bit_depth=depth,
        codec=codec,
        fps=fps,
        transfer=transfer,
        metadata=metadata,
        existing=existing,
        origin=origin if ext == ".exr" else (0, 0),
    )


def _rational(fps: float) -> tuple[int, int]:
    f = fps_fraction(fps)
    return (f.numerator, f.denominator)


def frame_rate(inputs: Mapping[str, InputPlan], opts: RenderOptions) -> float:
    """Frames per second of the output: --fps, else the inputs' own rate, else 24."""
    return opts.fps if opts.fps is not None else (_input_fps(inputs) or 24.0)


# Whose frame rate the output takes: the paintings' (T1's), else the base's, else the weights'.
_FPS_ORDER = {Role.painting: 0, Role.base: 1, Role.weight: 2}


def _input_fps(inputs: Mapping[str, InputPlan]) -> float | None:
    for plan in sorted(inputs.values(), key=lambda p: _FPS_ORDER[p.role]):
        for props in plan.props.values():
            if props.fps:
                return props.fps
    return None
