"""The tuner's page on several lights and on a ramp, in a real headless Chromium (as test_tune.py):
a group of controls per light, labelled by its name, edits that light's chain; a ramp's knots
are sliders; the command shown and the recipe saved are the whole look's; two lights play back;
the composite shown is numpy's (tests/pipeline/lights_refs.py).

Every wait has one generous safety-net ceiling (test_tune.SAFETY_NET_S), never a speed limit.
"""

import numpy as np
import pytest

from bary_comp import filters
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from tests.lookdev.test_tune import (  # noqa: F401 - browser and chromium are fixtures
    browser,
    chromium,
    decode_png,
    renders,
    settled,
    shown_bytes,
    wait_for,
)
from tests.lookdev.test_tune_lights import InputsTuner, display_codes
from tests.lookdev.test_tune_player import play_and_watch, press
from tests.pipeline.lights_refs import lights_reference, ramp_reference, values, write_inputs


def shows(browser, want) -> None:
    got = decode_png(shown_bytes(browser)).astype(np.float64)
    assert got.shape == want.shape
    assert np.abs(got - want).max() <= 0.5 + 1e-3


@pytest.fixture
def lights(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1,))
    rim = Light("rim", rim.painting, rim.weight, chain="invert")
    t = InputsTuner(light_inputs(base, [key, rim], RenderOptions()), tmp_path)
    yield t, base, [key, rim]
    t.close()


def test_a_group_of_controls_per_light(browser, lights, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select

    tuner, base, (key, rim) = lights
    t0, t1 = values(base, 1), [values(x.painting, 1) for x in (key, rim)]
    w_key, w_rim = values(key.weight, 1), values(rim.weight, 1)
    browser.get(tuner.url)
    settled(browser, 0)
    groups = browser.find_elements(By.CSS_SELECTOR, "fieldset.light")
    assert [g.get_attribute("data-light") for g in groups] == ["key", "rim"]
    assert [g.find_element(By.TAG_NAME, "legend").text for g in groups] == ["key", "rim"]
    assert [f.get_attribute("data-filter") for f in groups[1].find_elements(By.CSS_SELECTOR, ".filter")] == ["invert"]
    assert not groups[0].find_elements(By.CSS_SELECTOR, ".filter")
    captions = [c.text for c in browser.find_elements(By.CSS_SELECTOR, "#images figure:not([hidden]) figcaption")]
    assert captions == ["W:key", "W:key as blended", "composite"]  # the views show the first light
    shows(browser, display_codes(lights_reference(t0, t1, [w_key, 1 - w_rim], "normalize")))

    # The Light menu picks the light the W views (and T1) show: rim's weight as read.
    pick = Select(browser.find_element(By.ID, "view-light"))
    assert [o.text for o in pick.options] == ["key", "rim"]
    count = renders(browser)
    pick.select_by_visible_text("rim")
    settled(browser, count)
    wait_for(browser, "document.getElementById('img-w').dataset.url.includes('light=rim')")
    captions = [c.text for c in browser.find_elements(By.CSS_SELECTOR, "#images figure:not([hidden]) figcaption")]
    assert captions == ["W:rim", "W:rim as blended", "composite"]
    got = decode_png(shown_bytes(browser, "w")).astype(np.float64)
    assert np.abs(got - display_codes(w_rim)).max() <= 0.5 + 1e-3
    pick.select_by_visible_text("key")
    wait_for(browser, "document.getElementById('img-w').dataset.url.includes('light=key')")

    # The first light is chosen: a filter added goes to key's chain.
    count = renders(browser)
    Select(browser.find_element(By.ID, "add-filter")).select_by_value("invert")
    browser.find_element(By.ID, "add").click()
    settled(browser, count)
    wait_for(browser, "document.getElementById('img-composite').dataset.chain === 'invert; invert'")
    shows(browser, display_codes(lights_reference(t0, t1, [1 - w_key, 1 - w_rim], "normalize")))

    # Removing rim's filter, in rim's group, leaves key's.
    count = renders(browser)
    rim_group = browser.find_element(By.CSS_SELECTOR, 'fieldset.light[data-light="rim"]')
    rim_group.find_element(By.CSS_SELECTOR, 'button[aria-label="remove invert"]').click()
    settled(browser, count)
    wait_for(browser, "document.getElementById('img-composite').dataset.chain === 'invert; (no filters)'")
    shows(browser, display_codes(lights_reference(t0, t1, [1 - w_key, w_rim], "normalize")))

    # Save writes the chosen light's chain, and names it.
    assert browser.find_element(By.ID, "save").text == "Save A W:key"
    browser.find_element(By.ID, "save").click()
    wait_for(browser, "document.body.dataset.saved === 'invert'")
    assert filters.load_chain(tuner.save_path) == filters.parse("invert")

    # The command shown is the whole look's, and Save recipe writes that look, nothing else.
    wait_for(browser, "document.body.dataset.commandLook === 'invert; (no filters)'")
    command = browser.find_element(By.ID, "command").text
    assert "--light-filter key=invert" in command and "--light-filter rim" not in command
    recipe = tmp_path / "look.recipe.toml"
    assert not recipe.exists()
    browser.find_element(By.ID, "save-recipe").click()
    wait_for(browser, "document.body.dataset.savedRecipe === 'invert; (no filters)'")
    assert recipe.read_text().count('chain = "invert"') == 1


def test_a_ramp_s_knots_are_sliders(browser, tmp_path):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    base, lights = write_inputs(tmp_path, ["a", "b"], frames=(1,))
    paintings = [base, lights[0].painting, lights[1].painting]
    inputs = ramp_inputs(paintings, lights[0].weight, Ramp((0.0, 0.5, 1.0)), RenderOptions())
    tuner = InputsTuner(inputs, tmp_path)
    try:
        p, w = [values(x, 1) for x in paintings], values(lights[0].weight, 1)
        browser.get(tuner.url)
        settled(browser, 0)
        shows(browser, display_codes(ramp_reference(p, w, (0.0, 0.5, 1.0))))
        sliders = browser.find_elements(By.CSS_SELECTOR, "fieldset.knots input[type=range]")
        assert [s.get_attribute("value") for s in sliders] == ["0", "0.5", "1"]
        count = renders(browser)
        sliders[1].send_keys(Keys.ARROW_LEFT * 20)  # 0.01 a step
        settled(browser, count)
        wait_for(browser, "document.getElementById('img-composite').dataset.chain.endsWith('knots=0,0.3,1')")
        shows(browser, display_codes(ramp_reference(p, w, (0.0, 0.3, 1.0))))
        wait_for(browser, "document.getElementById('command').textContent.includes('--knots 0.0,0.3,1.0')")
        # A knot stops short of its neighbour: the knots stay strictly increasing.
        count = renders(browser)
        sliders[1].send_keys(Keys.ARROW_LEFT * 40)
        settled(browser, count)
        wait_for(browser, "document.getElementById('img-composite').dataset.chain.endsWith('knots=0,0.01,1')")
        assert browser.execute_script("return document.body.dataset.error") != "1"
    finally:
        tuner.close()


def test_playback_of_two_lights(browser, tmp_path):
    from selenium.webdriver.common.by import By

    frames = range(1, 9)
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=frames)
    rim = Light("rim", rim.painting, rim.weight, chain="invert")
    tuner = InputsTuner(light_inputs(base, [key, rim], RenderOptions()), tmp_path)
    try:
        browser.get(tuner.url)
        settled(browser, 0)
        play_and_watch(browser, frames, shown=20)
        # Played frames are of both lights' chains.
        assert browser.find_element(By.ID, "img-composite").get_attribute("data-chain") == "(no filters); invert"
        press(browser, " ")
        wait_for(browser, "document.body.dataset.playing === '0' && document.body.dataset.busy === '0'")
        wait_for(browser, "document.getElementById('img-composite').dataset.proxy === '0'")
        # Paused, the frame it stopped on is numpy's composite of that frame.
        frame = int(browser.execute_script("return document.body.dataset.frame"))
        t1 = [values(x.painting, frame) for x in (key, rim)]
        weights = [values(key.weight, frame), 1 - values(rim.weight, frame)]
        shows(browser, display_codes(lights_reference(values(base, frame), t1, weights, "normalize")))
    finally:
        tuner.close()
