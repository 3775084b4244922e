"""The closed sets of choices a render takes, and its shared defaults, each defined once.

The command line offers these members, the pre-flight checks values against them and the code
compares with them. They are ``StrEnum``: a member is its value (``BlendSpace.linear ==
"linear"``, ``str(Missing.hold) == "hold"``), so the Python API takes plain strings too.

This module imports nothing, so that the command line's ``--help`` can use it.
"""

from __future__ import annotations

from enum import StrEnum

#: The proxy camera's vertical field of view (glTF's yfov), about a 32 mm lens on a full-frame camera.
DEFAULT_FOV_DEG = 40.0
#: How far the proxy camera looks down: with a 40 degree field of view its horizon is 13 % of the
#: image's height below the top, so a ground (water, a table) anywhere below that is seen.
DEFAULT_TILT_DEG = 15.0
#: Grid cells of the proxy meshes' interiors, in pixels: a region of A pixels gets about
#: 2 A / cell_px^2 triangles inside and a band of about two per outline pixel around them.
DEFAULT_CELL_PX = 4

#: Images larger than this many pixels (data or display window) are refused (``--max-pixels``).
DEFAULT_MAX_PIXELS = 100_000_000
#: The scene stage's samples per pixel of a pass without its own (``--samples``).
DEFAULT_SCENE_SAMPLES = 16
#: The scene stage's pixel filter width (Cycles' default, Blackman-Harris), in pixels.
DEFAULT_PIXEL_FILTER_PX = 1.5


class Missing(StrEnum):
    """What a gap inside a sequence gives: an error, the previous frame held, or black."""

    error = "error"
    hold = "hold"
    black = "black"


class BlendSpace(StrEnum):
    """Blend scene-linear values, or display-encoded (sRGB) values."""

    linear = "linear"
    display = "display"


class ExrType(StrEnum):
    half = "half"
    float = "float"


class ExrCompression(StrEnum):
    """OpenEXR's compressions, by OpenImageIO's names."""

    none = "none"
    rle = "rle"
    zips = "zips"
    zip = "zip"
    piz = "piz"
    pxr24 = "pxr24"
    b44 = "b44"
    b44a = "b44a"
    dwaa = "dwaa"
    dwab = "dwab"


class CodecName(StrEnum):
    """The video codecs bary-comp writes (their settings: ``bary_comp.io.video_write.CODECS``)."""

    h264 = "h264"
    h265 = "h265"
    prores = "prores"
    prores4444 = "prores4444"
    vp9 = "vp9"
    ffv1 = "ffv1"


class WeightPolicy(StrEnum):
    """What several lights' weights may do when a channel's weights sum past 1.

    ``normalize`` clamps each weight to [0, 1] and divides the weights of a channel by their sum
    where it exceeds 1, so the composite stays inside the box of the paintings (the barycentric
    property); ``clamp`` clamps each weight to [0, 1] only; ``free`` sets no limit (HDR
    extrapolation). With one light ``normalize`` and ``clamp`` are today's clamp of W.
    """

    normalize = "normalize"
    clamp = "clamp"
    free = "free"


class RampBasis(StrEnum):
    """How a tonal ramp turns one weight into the weights of N paintings: piecewise-linear
    hats at the knots (the knot's painting at a knot), or Bernstein polynomials (smooth)."""

    linear = "linear"
    bernstein = "bernstein"


def one_of(choices: type[StrEnum]) -> str:
    """``"error, hold or black"``: the members for a message."""
    names = [str(m) for m in choices]
    return ", ".join(names[:-1]) + " or " + names[-1]


class Completion(StrEnum):
    """What a proxy object gets where a nearer object's mask hides part of it: ``hull`` adds the
    hidden pixels inside its convex hull that touch it (its outline continues behind the nearer
    object, so reflections and shadows show a whole shape); ``none`` keeps its mask as drawn."""

    hull = "hull"
    none = "none"


class SceneEngine(StrEnum):
    """The Blender engine the scene stage renders its passes with (EEVEE: previews only)."""

    cycles = "cycles"
    eevee = "eevee"


class Projection(StrEnum):
    """How the paintings are projected onto the proxies: from the render camera at every frame,
    or from a fixed camera and frame onto the objects' rest positions (the texture moves with them)."""

    camera = "camera"
    sticky = "sticky"


class SceneLights(StrEnum):
    """W of all the scene's lights together, or also one W per light (and the world) that sum to it."""

    combined = "combined"
    separate = "separate"


class LightRig(StrEnum):
    """A light the scene stage adds to the W passes: ``sun-arc``, a key sun that moves across the
    scene over its frames (docs/scene-protocol.md, "Light rig"), or ``none``. The default is
    sun-arc for a scene without a light (a proxy from masks has none), none otherwise."""

    sun_arc = "sun-arc"
    none = "none"


class PaintingSpace(StrEnum):
    """A painting's colour space as Blender decodes it: sRGB-encoded, scene-linear Rec.709, or
    values taken as they are."""

    srgb = "srgb"
    linear = "linear"
    raw = "raw"
