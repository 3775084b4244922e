"""The tuner's preview path: views at a preview width are the area average of the render's light;
proxies run the chain on downscaled inputs with pixel sizes scaled; the caches that playback fills
stay bounded whatever the sequence's length. No browser: HTTP requests and the session."""

import json

import numpy as np
import pytest

from bary_comp import filters
from bary_comp.lookdev.tune import TuneSession
from bary_comp.lookdev.tune.proxy import proxy_chain
from bary_comp.pipeline.options import RenderOptions
from tests.filters import references as ref
from tests.imagefiles import write_sequence
from tests.lookdev.test_tune import Tuner, decode_png


@pytest.fixture
def tuner(seqs, tmp_path):
    root, _ = seqs
    t = Tuner(root, tmp_path)
    yield t
    t.close()


def stored(root, frame):
    return {k: ref.png_values(root / k / f"x.{frame}.png") for k in ("T0", "T1", "W")}


def halve(x):
    """2 x 2 means (what area averaging to half the width is), in numpy."""
    return (x[0::2, 0::2] + x[1::2, 0::2] + x[0::2, 1::2] + x[1::2, 1::2]) / 4.0


def codes(linear):
    return np.clip(ref.srgb_encode(linear), 0, 1) * 255


def test_a_preview_width_averages_the_light_of_the_render(tuner):
    status, headers, body = tuner.get("/render?frame=1003&chain=invert&width=8")
    assert status == 200 and headers["X-Bary-Proxy"] == "0"
    s = stored(tuner.root, 1003)
    want = codes(halve(ref.blend(s["T0"], s["T1"], 1.0 - s["W"])))
    got = decode_png(body)
    assert got.shape == (6, 8, 3)
    assert np.abs(got - want).max() <= 0.5 + 1e-3


def test_a_proxy_blurs_the_downscaled_inputs_with_a_scaled_sigma(tuner):
    status, headers, body = tuner.get("/render?frame=1002&chain=blur=sigma_px=2&width=8&proxy=1")
    assert status == 200 and headers["X-Bary-Proxy"] == "1" and headers["X-Bary-Chain"] == "blur"
    s = {k: halve(v) for k, v in stored(tuner.root, 1002).items()}
    want = codes(ref.blend(s["T0"], s["T1"], ref.gaussian_blur(s["W"], 1.0, 4)))
    assert np.abs(decode_png(body) - want).max() <= 0.5 + 1e-3


def test_no_proxy_where_a_pixel_size_cannot_shrink_or_at_full_width(tuner):
    _, headers, _ = tuner.get("/render?frame=1002&chain=dither=dot_px=1&width=8&proxy=1")
    assert headers["X-Bary-Proxy"] == "0"
    _, headers, body = tuner.get("/render?frame=1002&chain=blur&width=16&proxy=1")
    assert headers["X-Bary-Proxy"] == "0" and decode_png(body).shape == (12, 16, 3)
    assert proxy_chain(filters.parse("dither=dot_px=4,blur=sigma_px=3,hue=30"), 0.5) == filters.parse(
        "dither=dot_px=2,blur=sigma_px=1.5,hue=30"
    )
    assert proxy_chain(filters.parse("dither=dot_px=1"), 0.5) is None


@pytest.mark.parametrize(
    "query, message",
    [
        ("width=8.5", "width must be a whole number of pixels"),
        ("width=0", "width must be at least 1 pixel"),
    ],
)
def test_bad_widths_are_400(tuner, query, message):
    status, _, body = tuner.get(f"/render?frame=1001&{query}")
    assert status == 400 and message in json.loads(body)["error"]


def test_state_offers_preview_widths_and_the_fps(tuner, seqs):
    state = json.loads(tuner.get("/api/state")[2])
    assert state["fps"] == 24.0 and state["preview_widths"] == [16]  # PNGs carry no fps: 24
    root, _ = seqs
    session = TuneSession(str(root / "T0"), str(root / "T1"), str(root / "W"), RenderOptions(fps=12.5), preview_width=8)
    assert session.state()["fps"] == 12.5 and session.state()["preview_widths"] == [8]


@pytest.fixture
def long_sequence(tmp_path):
    rng = np.random.default_rng(3)
    for label in ("T0", "T1", "W"):
        write_sequence(
            tmp_path / label, "x", {f: rng.integers(0, 256, (12, 16, 3)).astype(np.uint8) for f in range(1, 61)}
        )
    return tmp_path


def test_playing_a_long_sequence_keeps_the_caches_bounded(long_sequence):
    root = long_sequence
    session = TuneSession(str(root / "T0"), str(root / "T1"), str(root / "W"), RenderOptions(), view_budget=20_000)
    chain = filters.parse("temporal=radius_frames=2,blur")
    for _loop in range(2):
        for frame in range(1, 61):
            session.render(frame, chain, width=16)
    one_frame = 5 * 12 * 16 * 3
    assert session._views.bytes <= 20_000 + one_frame
    renderer = session.renderer(chain)
    # Intermediates within the playback window of the last frame only, not one per frame seen.
    assert 0 < renderer.wstage.held <= 16 + 2 + 1


def test_rgba_inputs_show_the_colour_the_render_blends(tmp_path):
    # The tuner reads no alpha (the page shows colour; each channel is blended alone): its
    # composite of RGBA EXRs is the colour numpy blends from the stored values.
    rng = np.random.default_rng(5)
    values = {}
    for label in ("T0", "T1", "W"):
        values[label] = rng.random((12, 16, 4), dtype=np.float32)
        write_sequence(tmp_path / label, "x", {1: values[label]}, ext="exr", channels=("R", "G", "B", "A"))
    t = Tuner(tmp_path, tmp_path, chain="")
    try:
        status, _, body = t.get("/render?frame=1&chain=gamma=gamma=1.5&full=1")
    finally:
        t.close()
    assert status == 200
    w = ref.srgb_decode(ref.gamma(ref.srgb_encode(values["W"][:, :, :3].astype(np.float64)), 1.5))
    want = codes(ref.blend(values["T0"][:, :, :3], values["T1"][:, :, :3], w))
    assert np.abs(decode_png(body) - want).max() <= 0.5 + 1e-3


def test_w_as_read_is_the_same_for_every_chain_and_never_a_proxy(tuner):
    status, headers, body = tuner.get("/render?frame=1002&chain=blur=sigma_px=3&view=w&width=8&proxy=1")
    assert status == 200 and headers["X-Bary-Proxy"] == "0"
    assert np.abs(decode_png(body) - codes(halve(stored(tuner.root, 1002)["W"]))).max() <= 0.5 + 1e-3
    assert tuner.get("/render?frame=1002&chain=invert&view=w&width=8")[2] == body
