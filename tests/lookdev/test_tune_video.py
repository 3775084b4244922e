"""The tuner on video inputs, in a real headless Chromium (as test_tune.py), the videos made with
PyAV (tests/videofiles.py): W an H.264 mp4 beside PNG sequences of T0 and T1, then all three
videos (T1 a ProRes mov) shown at a preview width, through proxies. The page shows the videos'
frames composited as numpy computes them from PyAV's own decode, steps frames forwards and back
(a seek in the video) and plays at the video's rate.

Every wait has one generous safety-net ceiling (test_tune.SAFETY_NET_S), never a speed limit.
"""

import numpy as np
import pytest

from tests.filters import references as ref
from tests.imagefiles import write_sequence
from tests.lookdev.test_tune import (  # noqa: F401 - browser and chromium are fixtures
    Tuner,
    browser,
    chromium,
    decode_png,
    renders,
    settled,
    shown_bytes,
    wait_for,
)
from tests.lookdev.test_tune_player import frames_seen, press, watch_frames
from tests.videofiles import decoded_planes, reference_rgb, write_video

FRAMES = range(1, 13)  # the video's first frame lines up with the sequences' first, 1


@pytest.fixture
def video_clip(tmp_path):
    rng = np.random.default_rng(7)
    root = tmp_path / "clip"
    for label in ("T0", "T1"):
        write_sequence(root / label, "x", {f: rng.integers(0, 256, (48, 64, 3)).astype(np.uint8) for f in FRAMES})
    # BT.709 limited range, 12 frames of random codes at 24 fps: every frame differs.
    write_video(root / "w.mp4", "libx264", "yuv420p", frames=len(FRAMES), size=(64, 48), seed=3)
    return root


@pytest.fixture
def video_tuner(video_clip, tmp_path):
    t = Tuner(video_clip, tmp_path, chain="invert", inputs=(video_clip / "T0", video_clip / "T1", video_clip / "w.mp4"))
    yield t
    t.close()


def expected(root, frame: int) -> dict[str, np.ndarray]:
    """W as read and the composite with ``invert``, as 8-bit sRGB values (float), from PyAV's
    decode of the video (BT.709 limited range, inverted with numpy) and the stored PNG codes."""
    w_display = reference_rgb(decoded_planes(root / "w.mp4")[frame - 1], "bt709", False)
    w = ref.srgb_decode(w_display)
    t0, t1 = (ref.png_values(root / k / f"x.{frame:04d}.png") for k in ("T0", "T1"))
    composite = np.clip(ref.srgb_encode(ref.blend(t0, t1, 1.0 - w)), 0, 1) * 255
    return {"w": w_display * 255, "composite": composite}


def assert_shows(browser, root, frame: int) -> None:
    wait_for(browser, f"document.getElementById('img-composite').dataset.url.includes('frame={frame}&')")
    want = expected(root, frame)
    for view in ("w", "composite"):
        got = decode_png(shown_bytes(browser, view)).astype(np.float64)
        assert got.shape == (48, 64, 3)
        # Rounding to 8 bits, and the decode's float32 rounding.
        assert np.abs(got - want[view]).max() <= 0.5 + 1e-3, (frame, view)


def test_the_tuner_shows_steps_and_plays_a_video_input(browser, video_tuner):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    root = video_tuner.root
    browser.get(video_tuner.url)
    settled(browser, 0)
    assert browser.execute_script("return state.frames") == list(FRAMES)
    assert "24 fps" in browser.find_element(By.ID, "inputs").text
    assert_shows(browser, root, 1)

    def step(keys, frame):
        count = renders(browser)
        press(browser, keys)
        settled(browser, count)
        assert_shows(browser, root, frame)

    step(Keys.ARROW_RIGHT * 3, 4)
    step(Keys.ARROW_LEFT, 3)  # backwards: the decoder seeks
    step(Keys.END, 12)
    step(Keys.HOME, 1)

    watch_frames(browser)
    press(browser, " ")
    wait_for(browser, "document.body.dataset.playing === '1' && Number(document.body.dataset.shown) >= 24")
    wait_for(browser, "Number(document.body.dataset.fps) > 0")
    assert "of 24 fps" in browser.find_element(By.ID, "fps-label").text
    seen = frames_seen(browser)
    assert len(set(seen)) >= 3 and set(seen) <= set(FRAMES)  # it loops over the video's frames
    count = renders(browser)
    press(browser, " ")
    wait_for(browser, "document.body.dataset.playing === '0'")
    settled(browser, count)
    assert_shows(browser, root, int(browser.execute_script("return document.body.dataset.frame")))


@pytest.fixture
def all_video(tmp_path):
    """T0 and W H.264 mp4s and T1 a ProRes 422 mov, 12 frames of 64 x 48 at 24 fps each."""
    root = tmp_path / "videos"
    root.mkdir()
    write_video(root / "t0.mp4", "libx264", "yuv420p", frames=len(FRAMES), seed=1)
    write_video(root / "t1.mov", "prores_ks", "yuv422p10le", frames=len(FRAMES), seed=2)
    write_video(root / "w.mp4", "libx264", "yuv420p", frames=len(FRAMES), seed=3)
    return root


def composite_at_half_width(root, frame: int) -> np.ndarray:
    """The composite (W as read) of ``frame`` at half width, as 8-bit sRGB values (float): each
    preview pixel is the mean of the light of the 2 x 2 rendered pixels it covers."""
    lin = {
        k: ref.srgb_decode(reference_rgb(decoded_planes(root / name)[frame - 1], "bt709", False))
        for k, name in (("T0", "t0.mp4"), ("T1", "t1.mov"), ("W", "w.mp4"))
    }
    c = ref.blend(lin["T0"], lin["T1"], lin["W"])
    half = (c[0::2, 0::2] + c[1::2, 0::2] + c[0::2, 1::2] + c[1::2, 1::2]) / 4.0
    return np.clip(ref.srgb_encode(half), 0, 1) * 255


@pytest.fixture
def video_proxies(all_video, tmp_path):
    """No chain, at a preview of half the width: proxies where a preview is asked for."""
    t = Tuner(
        all_video, tmp_path, chain="", preview_width=32, inputs=[all_video / n for n in ("t0.mp4", "t1.mov", "w.mp4")]
    )
    yield t
    t.close()


def test_three_videos_play_through_proxies_and_step_back(browser, video_proxies):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    tuner = video_proxies
    root = tuner.root
    browser.get(tuner.url)
    settled(browser, 0)
    assert browser.execute_script("return state.frames") == list(FRAMES)
    watch_frames(browser)
    press(browser, " ")
    wait_for(browser, "document.body.dataset.playing === '1' && Number(document.body.dataset.shown) >= 24")
    assert "of 24 fps" in browser.find_element(By.ID, "fps-label").text
    img = browser.find_element(By.ID, "img-composite")
    assert img.get_attribute("data-proxy") == "1" and "format=jpeg" in img.get_attribute("data-url")
    seen = frames_seen(browser)
    assert len(set(seen)) >= 3 and set(seen) <= set(FRAMES)
    press(browser, " ")
    wait_for(browser, "document.body.dataset.playing === '0' && document.body.dataset.busy === '0'")
    wait_for(browser, "document.getElementById('img-composite').dataset.proxy === '0'")
    stopped = int(browser.execute_script("return document.body.dataset.frame"))
    back = max(1, stopped - 1)
    count = renders(browser)
    press(browser, Keys.ARROW_LEFT)  # a frame back in three decoders at once
    settled(browser, count)
    wait_for(browser, f"document.getElementById('img-composite').dataset.url.includes('frame={back}&')")
    wait_for(browser, "document.getElementById('img-composite').dataset.proxy === '0'")
    got = decode_png(shown_bytes(browser)).astype(np.float64)
    assert got.shape == (24, 32, 3)
    assert np.abs(got - composite_at_half_width(root, back)).max() <= 0.5 + 1e-3
