"""motion=fixed|flow|boil of the pattern filters: what stays, what is redrawn, what moves."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FrameContext

PATTERN_FILTERS = {
    "dither": lambda **kw: F.Dither(method="blue-noise", **kw),
    "halftone": lambda **kw: F.Halftone(**kw),
    "grain": lambda **kw: F.Grain(**kw),
    "paper": lambda **kw: F.Paper(**kw),
    "granulate": lambda **kw: F.Granulate(**kw),
}


def scene(frame, h=96, w=128, speed_px=2):
    """A smooth, textured W (mid-grey on average) moving right by ``speed_px`` per frame."""
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    x = x - speed_px * frame
    v = 0.5 + 0.2 * np.sin(x / 5.0) * np.cos(y / 7.0) + 0.1 * np.sin((x + 2 * y) / 11.0)
    return v[:, :, None].astype(np.float32)


def run(f, frame, frames=None, make=scene):
    nb = {}
    for o in range(-f.radius_frames, f.radius_frames + 1):
        if frames is None or frame + o in frames:
            nb[o] = make(frame + o)
    return f(make(frame), FrameContext(frame=frame, blend_space="display", neighbours=nb))


@pytest.mark.parametrize("name", list(PATTERN_FILTERS))
def test_fixed_pattern_is_the_same_on_every_frame(name):
    f = PATTERN_FILTERS[name](motion="fixed")
    w = scene(0)
    a, b = (f(w, FrameContext(frame=k, blend_space="display")) for k in (4, 11))
    np.testing.assert_array_equal(a, b)
    assert f.radius_frames == 0


@pytest.mark.parametrize("name", list(PATTERN_FILTERS))
def test_boil_redraws_every_boil_frames(name):
    f = PATTERN_FILTERS[name](motion="boil", boil_frames=2)
    w = scene(0)
    out = {k: f(w, FrameContext(frame=k, blend_space="display")) for k in (10, 11, 12)}
    np.testing.assert_array_equal(out[10], out[11])  # on twos
    assert not np.array_equal(out[11], out[12])


def test_dither_and_grain_defaults_boil_every_frame_as_before():
    assert F.Dither().motion == "boil" and F.Dither().boil_frames == 1
    assert F.Grain().motion == "boil" and F.Grain().boil_frames == 1
    assert F.Halftone().motion == F.Paper().motion == F.Granulate().motion == "fixed"


@pytest.mark.parametrize("name", list(PATTERN_FILTERS))
def test_flow_needs_a_bounded_window(name):
    f = PATTERN_FILTERS[name](motion="flow", anchor_frames=5)
    assert f.radius_frames == 4
    assert F.Dither(method="floyd-steinberg", motion="flow").radius_frames == 0  # no pattern to carry


@pytest.mark.parametrize("name", list(PATTERN_FILTERS))
def test_flow_pattern_moves_with_w(name):
    """Anchored at frame 8: at frame 11 the pattern is the one laid at frame 8, moved 6 px right."""
    kw = dict(strength=0.5) if name in ("grain", "paper", "granulate") else {}
    f = PATTERN_FILTERS[name](motion="flow", anchor_frames=8, **kw)
    a = run(f, 8)
    b = run(f, 11)
    inner = (slice(16, -16), slice(24, -24))
    moved = np.roll(a, 6, axis=1)[inner]
    same_place = np.mean(np.abs(b[inner] - moved))
    fixed_place = np.mean(np.abs(b[inner] - a[inner]))
    assert same_place < 0.1 * fixed_place
    # At the anchor the pattern is the fixed one, laid on the screen.
    fixed = PATTERN_FILTERS[name](motion="fixed", **kw)
    np.testing.assert_array_equal(a, fixed(scene(8), FrameContext(frame=8, blend_space="display")))


def test_flow_anchor_before_the_sequence_is_its_first_frame():
    f = F.Grain(motion="flow", anchor_frames=8)
    frames = range(10, 30)  # frame 12's anchor, 8, is not in the sequence
    got = run(f, 12, frames)
    # The same as anchoring at frame 10 explicitly: the texture laid there, carried 2 frames.
    g10 = run(F.Grain(motion="fixed"), 10, frames)
    assert np.mean(np.abs(got[16:-16, 24:-24] - np.roll(g10, 4, axis=1)[16:-16, 24:-24])) < 0.02


def test_flow_of_a_still_scene_is_the_anchor_pattern():
    w = scene(0)
    f = F.Halftone(motion="flow", anchor_frames=6)
    nb = {o: w for o in range(-5, 6)}
    out = f(w, FrameContext(frame=15, blend_space="display", neighbours=nb))
    anchor = F.Halftone(motion="fixed")(w, FrameContext(frame=12, blend_space="display"))
    assert np.mean(out != anchor) < 0.01


def flat_disc_scene(frame, h=200, w=300, radius_px=90, speed_px=2):
    """W: a flat disc (little for a flow of W to follow) on a flat ground; T1: a noise texture
    that moves with the disc."""
    import cv2

    noise = np.random.default_rng(1).random((h, w + 64)).astype(np.float32)
    tex = cv2.GaussianBlur(noise, (0, 0), 2.0)
    tex = np.roll((tex - tex.mean()) / tex.std(), speed_px * frame, axis=1)[:, :w]
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    u = x - speed_px * frame - w / 2
    disc = (u * u + (y - h / 2) ** 2) < radius_px**2
    wv = np.where(disc, 0.6, 0.3).astype(np.float32)[:, :, None]
    t1 = np.repeat(np.clip(0.5 + 0.15 * tex, 0, 1)[:, :, None], 3, axis=2)
    return wv, t1.astype(np.float32)


def test_flow_of_t1_carries_the_pattern_where_w_is_flat():
    """Anchored at frame 8: at frame 11 the disc has moved 6 px; T1's flow follows it inside,
    W's flow only guesses from the rim."""
    scenes = {f: flat_disc_scene(f) for f in range(1, 19)}

    def render(guide, frame):
        f = F.Grain(strength=0.5, motion="flow", anchor_frames=8, flow_guide=guide)
        w, t1 = scenes[frame]
        nb = {o: scenes[frame + o][0] for o in range(-7, 8)}
        ng = {o: {"t1": scenes[frame + o][1]} for o in range(-7, 8)}
        ctx = FrameContext(frame=frame, blend_space="display", guides={"t1": t1}, neighbours=nb, neighbour_guides=ng)
        return f(w, ctx)

    inside = (slice(70, 130), slice(136, 196))  # the disc's middle at frames 8 and 11
    moved = {}
    for guide in ("t1", "w"):
        a, b = render(guide, 8), render(guide, 11)
        moved[guide] = np.mean(np.abs(b[inside] - np.roll(a, 6, axis=1)[inside]))
        still = np.mean(np.abs(b[inside] - a[inside]))
    assert moved["t1"] < 0.05 * still
    assert moved["t1"] < 0.2 * moved["w"]


def test_flow_of_t1_needs_the_guides():
    f = F.Halftone(motion="flow", anchor_frames=4, flow_guide="t1")
    w = scene(0)
    with pytest.raises(F.FilterError, match="flow_guide=t1 needs"):
        f(w, FrameContext(frame=3, neighbours={o: w for o in range(-3, 4)}))
