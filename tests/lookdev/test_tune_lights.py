"""The tuner on several lights and on a tonal ramp (TuneSession.for_inputs): each weight has its
own chain in a render request, a ramp's knots move, and the pictures equal numpy's composite of
the stored values (tests/pipeline/lights_refs.py). HTTP requests, no browser; the page
is tested in test_tune_lights_page.py."""

import json
import threading
from urllib.parse import urlencode

import numpy as np
import pytest

from bary_comp.lookdev.tune import TuneSession, make_server
from bary_comp.pipeline.inputs import Light, Ramp, light_inputs, ramp_inputs
from bary_comp.pipeline.options import RenderOptions
from tests.imagefiles import srgb_encode
from tests.lookdev.test_tune import Tuner, decode_png
from tests.pipeline.lights_refs import lights_reference, ramp_reference, values, write_inputs


def display_codes(linear):
    """8-bit sRGB values (float) of linear light, clipped to [0, 1] as the display output is."""
    return np.clip(srgb_encode(np.clip(linear, 0, 1)), 0, 1) * 255


class InputsTuner(Tuner):
    """A tuner's server on any inputs (Tuner's requests and close)."""

    def __init__(self, inputs, tmp_path, preview_width=640):
        self.root = tmp_path
        self.save_path = tmp_path / "look.toml"
        self.session = TuneSession.for_inputs(
            inputs, RenderOptions(), save_path=self.save_path, preview_width=preview_width
        )
        self.server = make_server(self.session, "127.0.0.1", 0)
        self.port = self.server.server_address[1]
        self.url = f"http://127.0.0.1:{self.port}/"
        self.thread = threading.Thread(target=self.server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True)
        self.thread.start()


@pytest.fixture
def lights(tmp_path):
    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"], frames=(1, 2))
    rim = Light("rim", rim.painting, rim.weight, chain="invert")
    t = InputsTuner(light_inputs(base, [key, rim], RenderOptions()), tmp_path)
    yield t, base, [key, rim]
    t.close()


def render(tuner, **query):
    status, headers, body = tuner.get("/render?" + urlencode({"full": 1, **query}))
    return status, headers, body


def test_each_light_has_its_own_chain(lights):
    tuner, base, (key, rim) = lights
    state = json.loads(tuner.get("/api/state")[2])
    assert [(w["label"], w["light"], w["chain"]) for w in state["weights"]] == [
        ("W:key", "key", ""),
        ("W:rim", "rim", "invert"),
    ]
    assert state["ramp"] is None and set(state["inputs"]) == {"T0", "T1:key", "T1:rim", "W:key", "W:rim"}
    assert state["command"].endswith("--light-filter rim=invert -o out.mp4")  # test_tune_save.py renders it
    t0, t1 = values(base, 2), [values(x.painting, 2) for x in (key, rim)]
    w_key, w_rim = values(key.weight, 2), values(rim.weight, 2)
    for chains, weights in (
        (["", "invert"], [w_key, 1 - w_rim]),  # the look the tuner started with
        (["invert", ""], [1 - w_key, w_rim]),
        (["", ""], [w_key, w_rim]),
    ):
        status, headers, body = render(tuner, frame=2, chains=json.dumps(chains))
        assert status == 200, body
        assert headers["X-Bary-Look"] == "; ".join(c or "(no filters)" for c in chains)
        want = display_codes(lights_reference(t0, t1, weights, "normalize"))
        assert np.abs(decode_png(body) - want).max() <= 0.5 + 1e-3, chains
    # Without chains, the started look; T1 and W are the first light's.
    status, _, body = render(tuner, frame=2)
    assert (
        np.abs(decode_png(body) - display_codes(lights_reference(t0, t1, [w_key, 1 - w_rim], "normalize"))).max()
        <= 0.501
    )
    assert np.abs(decode_png(render(tuner, frame=2, view="t1")[2]) - display_codes(t1[0])).max() <= 0.501
    assert np.abs(decode_png(render(tuner, frame=2, view="w")[2]) - display_codes(w_key)).max() <= 0.501


def blended(weights):
    """The weights as the normalize policy blends them: clamped to [0, 1], each channel divided
    by the sum of the lights' where it passes 1."""
    clamped = [np.clip(w, 0.0, 1.0) for w in weights]
    total = sum(clamped)
    return [w / np.maximum(total, 1.0) for w in clamped]


def test_the_t1_and_w_views_show_the_light_asked_for(lights):
    tuner, base, (key, rim) = lights
    state = json.loads(tuner.get("/api/state")[2])
    assert [(w["light"], w["painting"]) for w in state["weights"]] == [("key", "T1:key"), ("rim", "T1:rim")]
    t1 = [values(x.painting, 2) for x in (key, rim)]
    w = [values(x.weight, 2) for x in (key, rim)]
    as_blended = blended([w[0], 1 - w[1]])  # the started look: rim's chain is invert
    for light, k in (("key", 0), ("rim", 1), (None, 0)):
        query = {"frame": 2} if light is None else {"frame": 2, "light": light}
        for view, want in (("t1", t1[k]), ("w", w[k]), ("w_filtered", as_blended[k])):
            status, _, body = render(tuner, view=view, **query)
            assert status == 200, body
            assert np.abs(decode_png(body) - display_codes(want)).max() <= 0.501, (light, view)
    # T0 and the composite do not depend on the light named.
    for view in ("t0", "composite"):
        assert render(tuner, frame=2, view=view, light="rim")[2] == render(tuner, frame=2, view=view)[2]
    # A look of its own: the rim weight after its chain follows the chains asked for.
    status, _, body = render(tuner, frame=2, view="w_filtered", light="rim", chains=json.dumps(["", ""]))
    assert np.abs(decode_png(body) - display_codes(blended(w)[1])).max() <= 0.501
    status, _, body = render(tuner, frame=2, view="w", light="fill")
    assert (
        status == 400 and "light must be one of the lights' names (key, rim), got 'fill'" in json.loads(body)["error"]
    )


@pytest.mark.parametrize(
    "query, message",
    [
        ({"chains": '["invert"]'}, "2 filtergraph(s), one per weight (W:key, W:rim)"),
        ({"chains": '["", "bogus"]'}, "W:rim: unknown filter 'bogus'"),
        ({"chains": "invert"}, "chains must be a JSON list"),
        ({"knots": "0,1"}, "not a ramp"),
    ],
)
def test_bad_looks_are_400_with_the_message(lights, query, message):
    tuner = lights[0]
    status, _, body = render(tuner, frame=1, **query)
    assert status == 400 and message in json.loads(body)["error"]


@pytest.fixture
def ramp(tmp_path):
    base, lights = write_inputs(tmp_path, ["a", "b"], frames=(1,))
    paintings = [base, lights[0].painting, lights[1].painting]
    t = InputsTuner(ramp_inputs(paintings, lights[0].weight, Ramp((0.0, 0.5, 1.0)), RenderOptions()), tmp_path)
    yield t, paintings, lights[0].weight
    t.close()


def test_a_ramp_s_knots_move(ramp):
    tuner, paintings, weight = ramp
    state = json.loads(tuner.get("/api/state")[2])
    assert state["ramp"] == {"knots": [0.0, 0.5, 1.0], "basis": "linear", "paintings": ["P0", "P1", "P2"]}
    p, w = [values(x, 1) for x in paintings], values(weight, 1)
    for knots in ((0.0, 0.5, 1.0), (0.0, 0.2, 1.0), (0.1, 0.8, 0.9)):
        status, headers, body = render(tuner, frame=1, knots=",".join(map(str, knots)), chain="invert")
        assert status == 200, body
        assert headers["X-Bary-Look"] == f"invert; knots={','.join(f'{k:g}' for k in knots)}"
        assert np.abs(decode_png(body) - display_codes(ramp_reference(p, 1 - w, knots))).max() <= 0.5 + 1e-3
    for bad, message in (("0,0.5", "give 3 finite numbers"), ("0,0.7,0.6", "increase strictly"), ("0,x,1", "numbers")):
        status, _, body = render(tuner, frame=1, knots=bad)
        assert status == 400 and message in json.loads(body)["error"]
