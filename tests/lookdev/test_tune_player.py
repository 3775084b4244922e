"""The tuner as a player, in a real headless Chromium (as test_tune.py): playback advances frames
and reports its fps, in and out points bound it, the keyboard steps frames, the A/B wipe moves,
and a chain saved from side B renders on the command line to the pixels the page showed.

Every wait has one generous safety-net ceiling (test_tune.SAFETY_NET_S), never a speed limit.
"""

import subprocess
import sys

import numpy as np
import pytest

from bary_comp import filters
from tests.imagefiles import read_file, write_sequence
from tests.lookdev.test_tune import (  # noqa: F401 - browser and chromium are fixtures
    SAFETY_NET_S,
    Tuner,
    browser,
    chromium,
    decode_png,
    renders,
    settled,
    shown_bytes,
    wait_for,
)

FRAMES = range(1, 25)


@pytest.fixture
def clip(tmp_path):
    """24 frames of 64 x 48: T0 and T1 noise, W a bar that moves one frame to the next."""
    rng = np.random.default_rng(11)
    root = tmp_path / "clip"
    for label in ("T0", "T1"):
        write_sequence(root / label, "x", {f: rng.integers(0, 256, (48, 64, 3)).astype(np.uint8) for f in FRAMES})
    w = {}
    for f in FRAMES:
        frame = np.full((48, 64, 3), 40, np.uint8)
        frame[:, (f * 2) % 64 : (f * 2) % 64 + 8] = 230
        w[f] = frame
    write_sequence(root / "W", "x", w)
    return root


@pytest.fixture
def player(clip, tmp_path):
    t = Tuner(clip, tmp_path, chain="blur=sigma_px=2", preview_width=32)
    yield t
    t.close()


def watch_frames(driver):
    """Collect in the page every frame the player puts on screen."""
    driver.execute_script("""
        window.framesSeen = [];
        new MutationObserver(() => window.framesSeen.push(Number(document.body.dataset.frame)))
          .observe(document.body, { attributes: true, attributeFilter: ['data-frame'] });""")


def frames_seen(driver) -> list[int]:
    return driver.execute_script("return window.framesSeen;")


def play_and_watch(driver, frames, *, shown: int) -> None:
    """Press play, wait for ``shown`` frames and a reported fps, and check that the frames shown
    advance through ``frames``."""
    from selenium.webdriver.common.by import By

    watch_frames(driver)
    driver.find_element(By.ID, "play").click()
    wait_for(driver, f"document.body.dataset.playing === '1' && Number(document.body.dataset.shown) >= {shown}")
    wait_for(driver, "Number(document.body.dataset.fps) > 0")
    assert "of 24 fps" in driver.find_element(By.ID, "fps-label").text
    seen = frames_seen(driver)
    # A loaded machine drops frames (the playhead keeps time), so only a few distinct frames are sure.
    assert len(set(seen)) >= 3 and set(seen) <= set(frames)
    assert all(b != a for a, b in zip(seen, seen[1:]))  # each frame shown once, then the next


def press(driver, *keys):
    """Keys as a person types them with the page (not a control) focused."""
    from selenium.webdriver.common.action_chains import ActionChains

    driver.execute_script("document.activeElement && document.activeElement.blur();")
    ActionChains(driver).send_keys(*keys).perform()


def test_playback_advances_frames_and_reports_fps(browser, player):
    from selenium.webdriver.common.by import By

    browser.get(player.url)
    settled(browser, 0)
    play_and_watch(browser, FRAMES, shown=30)
    # Played frames are the proxies of the current chain at the preview width.
    img = browser.find_element(By.ID, "img-composite")
    assert img.get_attribute("data-proxy") == "1" and "width=32" in img.get_attribute("data-url")
    # A control changed while playing restarts from the current frame with the new chain.
    browser.execute_script("""const s = document.querySelector('.filter[data-index="0"] input[type=range]');
        s.value = '3'; s.dispatchEvent(new Event('input'));""")
    wait_for(browser, "document.getElementById('img-composite').dataset.chain === 'blur=sigma_px=3.0'")
    assert browser.execute_script("return document.body.dataset.playing") == "1"
    press(browser, " ")
    wait_for(browser, "document.body.dataset.playing === '0' && document.body.dataset.busy === '0'")
    # Paused, the frame it stopped on is shown exactly.
    wait_for(browser, "document.getElementById('img-composite').dataset.proxy === '0'")


def test_in_and_out_points_bound_playback(browser, player):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    browser.get(player.url)
    settled(browser, 0)
    press(browser, Keys.ARROW_RIGHT * 4, "[", Keys.ARROW_RIGHT * 3, "]")
    wait_for(browser, "document.body.dataset.range === '5-8'")
    assert browser.find_element(By.ID, "range-label").text == "in 5 out 8"
    watch_frames(browser)
    press(browser, " ")
    wait_for(browser, "Number(document.body.dataset.shown) >= 12")
    press(browser, " ")
    seen = frames_seen(browser)
    assert set(seen) <= {5, 6, 7, 8} and len(set(seen)) >= 2


def test_keyboard_steps_frames(browser, player):
    from selenium.webdriver.common.keys import Keys

    browser.get(player.url)
    settled(browser, 0)

    def shown_frame(keys, frame):
        count = renders(browser)
        press(browser, keys)
        settled(browser, count)
        wait_for(browser, f"document.getElementById('img-composite').dataset.url.includes('frame={frame}&')")
        assert browser.execute_script("return document.getElementById('frame-label').textContent") == str(frame)

    shown_frame(Keys.ARROW_RIGHT, 2)
    shown_frame(Keys.ARROW_RIGHT, 3)
    shown_frame(Keys.ARROW_LEFT, 2)
    shown_frame(Keys.END, 24)
    shown_frame(Keys.HOME, 1)
    shown_frame(Keys.ARROW_LEFT, 1)  # the first frame stays the first


def test_the_wipe_moves_and_side_by_side_shows_both(browser, player):
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    browser.get(player.url)
    settled(browser, 0)
    count = renders(browser)
    Select(browser.find_element(By.ID, "compare")).select_by_value("wipe")
    settled(browser, count)
    assert browser.execute_script("return document.body.dataset.split") == "0.500"
    stack = browser.find_element(By.ID, "stack")
    width = stack.size["width"]
    ActionChains(browser).move_to_element(stack).click_and_hold().move_by_offset(-width // 4, 0).release().perform()
    split = float(browser.execute_script("return document.body.dataset.split"))
    assert abs(split - 0.25) < 0.02
    clip = browser.execute_script("return document.getElementById('img-b').style.clipPath")
    assert clip.startswith("inset(0px 0px 0px 2") or clip.startswith("inset(0 0 0 2"), clip
    line = browser.find_element(By.ID, "split")
    assert abs(line.location["x"] - (stack.location["x"] + split * width)) <= 2

    count = renders(browser)
    Select(browser.find_element(By.ID, "compare")).select_by_value("side")
    settled(browser, count)
    a, b = browser.find_element(By.ID, "img-a"), browser.find_element(By.ID, "img-b")
    assert b.location["x"] >= a.location["x"] + a.size["width"]
    assert browser.execute_script("return document.getElementById('img-b').style.clipPath") == ""


def test_a_chain_saved_from_side_b_renders_on_the_command_line_as_shown(browser, player, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys
    from selenium.webdriver.support.ui import Select

    browser.get(player.url)
    settled(browser, 0)
    count = renders(browser)
    Select(browser.find_element(By.ID, "resolution")).select_by_value("full")
    settled(browser, count)
    count = renders(browser)
    browser.find_element(By.ID, "edit-b").click()  # B starts with no chain; comparing turns on
    settled(browser, count)
    count = renders(browser)
    Select(browser.find_element(By.ID, "preset")).select_by_value("vivid")
    browser.find_element(By.ID, "apply-preset").click()
    # the preset's chain comes from the server: its first filter's controls, then its render
    wait_for(browser, "document.querySelector('.filter[data-index=\"0\"] input[type=range]') !== null")
    settled(browser, count)
    slider = browser.find_element(By.CSS_SELECTOR, '.filter[data-index="0"] input[type=range]')
    count = renders(browser)
    slider.send_keys(Keys.ARROW_RIGHT * 3)
    settled(browser, count)
    count = renders(browser)
    press(browser, Keys.ARROW_RIGHT * 2)
    settled(browser, count)
    wait_for(browser, "document.getElementById('img-b').dataset.url.includes('frame=3&')")
    chain_b = browser.execute_script("return document.getElementById('img-b').dataset.chain")
    assert chain_b.startswith("hue=") and browser.find_element(By.ID, "chain-text").text == chain_b
    shown = decode_png(shown_bytes(browser, "b"))
    assert shown.shape == (48, 64, 3)
    assert (
        browser.execute_script("return document.getElementById('img-a').dataset.chain") == "blur"
    )  # sigma_px=2 is the default

    assert not player.save_path.exists()  # nothing is written without Save
    browser.find_element(By.ID, "save").click()
    wait_for(browser, "(document.getElementById('save-status').textContent || '').startsWith('saved B')")
    assert filters.load_chain(player.save_path) == filters.parse(chain_b)
    out = tmp_path / "out"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "bary_comp",
            str(player.root / "T0"),
            str(player.root / "T1"),
            str(player.root / "W"),
            "-o",
            str(out / "c.####.png"),
            "--chain",
            str(player.save_path),
            "--frames",
            "3",
            "--quiet",
        ],
        capture_output=True,
        text=True,
        timeout=SAFETY_NET_S,
    )
    assert r.returncode == 0, r.stderr
    rendered = read_file(out / "c.0003.png").astype(int)
    assert np.abs(rendered - shown.astype(int)).max() <= 1
    assert not np.array_equal(shown, decode_png(shown_bytes(browser, "a")))


def test_a_chain_change_fetches_only_the_views_it_changes(browser, player):
    browser.get(player.url)
    settled(browser, 0)
    before = browser.execute_script(
        "return [document.getElementById('img-w').src, document.getElementById('img-composite').src];"
    )
    count = renders(browser)
    browser.execute_script("""const s = document.querySelector('.filter[data-index="0"] input[type=range]');
        s.value = '3'; s.dispatchEvent(new Event('input'));""")
    settled(browser, count)
    after = browser.execute_script(
        "return [document.getElementById('img-w').src, document.getElementById('img-composite').src];"
    )
    assert after[0] == before[0] and after[1] != before[1]  # W as read stays; the composite is new
