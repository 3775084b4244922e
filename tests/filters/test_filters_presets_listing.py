"""Presets parse and run; the listing names every filter and parameter."""

from __future__ import annotations

import json

import numpy as np
import pytest

from bary_comp import filters as F
from bary_comp.filters import FilterError, FrameContext, parse
from tests.filters.helpers import smooth


def test_the_presets():
    assert set(F.PRESETS) == {"greenish", "vivid", "soft", "pointillist", "ink", "watercolour"}
    assert not set(F.PRESETS) & set(F.REGISTRY)
    names = {k: [f.name for f in v] for k, v in F.PRESETS.items()}
    assert names["greenish"] == ["hue"]
    assert set(names["vivid"]) == {"hue", "saturation"}
    assert names["soft"] == ["blur"] and F.PRESETS["soft"][0].sigma_px >= 8
    d = [f for f in F.PRESETS["pointillist"] if f.name == "dither"][0]
    assert d.dot_px > 1 and d.mode == "rgb"


@pytest.mark.parametrize("name", ["greenish", "vivid", "soft", "pointillist"])
def test_presets_parse_and_run(name, rng):
    chain = F.preset(name)
    assert parse(name) == chain == parse(str(chain))
    w = smooth(rng)
    out = chain(w, FrameContext(frame=1))
    assert out.shape == w.shape and out.dtype == np.float32 and np.isfinite(out).all()
    assert np.abs(out - w).max() > 0.01


def test_greenish_turns_warm_toward_green():
    w = np.zeros((8, 8, 3), np.float32)
    w[..., 0], w[..., 1], w[..., 2] = 0.7, 0.3, 0.05  # orange
    out = F.preset("greenish")(w)
    assert out[..., 1].mean() > out[..., 0].mean()


def test_unknown_preset():
    with pytest.raises(FilterError, match="unknown preset 'x'; presets: greenish"):
        F.preset("x")


def test_describe_is_complete_and_json_able():
    info = F.describe()
    assert [d["name"] for d in info] == list(F.REGISTRY)
    for d, cls in zip(info, F.FILTER_CLASSES):
        assert d["summary"] and d["colour_space"] and d["identity"]
        assert [p["name"] for p in d["params"]] == [p.name for p in F.params_of(cls)]
        for p in d["params"]:
            assert p["doc"]
            assert (p["choices"] is None) != (p["range"] is None) or p["type"] in ("bool", "path")
    assert json.loads(json.dumps(F.describe_all()))["presets"][0]["name"] == "greenish"


def test_listing_contains_every_filter_and_param():
    text = F.format_listing()
    for cls in F.FILTER_CLASSES:
        assert f"\n{cls.name}: " in text
        for p in F.params_of(cls):
            assert p.name in text and p.doc in text
    for name in F.PRESETS:
        assert name in text


def test_import_is_light():
    import subprocess
    import sys

    code = "import sys, bary_comp.filters; print(sorted(m for m in ('cv2', 'scipy', 'colour', 'skimage', 'tomllib') if m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_the_medium_presets(rng):
    names = {k: [f.name for f in F.PRESETS[k]] for k in ("ink", "watercolour")}
    assert names["ink"] == ["saturation", "posterize", "darken_edges", "paper"]
    assert names["watercolour"] == ["regions", "blur", "darken_edges", "granulate", "paper"]
    assert F.PRESETS["ink"][0].factor == 0.0  # grey ink
    w = smooth(rng)
    ctx = FrameContext(frame=2, guides={"t1": smooth(rng), "t0": smooth(rng), "w": w})
    for name in ("ink", "watercolour"):
        chain = F.preset(name)
        assert parse(name) == chain == parse(str(chain))
        out = chain(w, ctx)
        assert out.shape == w.shape and np.isfinite(out).all()
        np.testing.assert_array_equal(out, chain(w, ctx))  # deterministic
    ink = F.preset("ink")(w, ctx)
    assert np.allclose(ink[:, :, 0], ink[:, :, 1]) and np.allclose(ink[:, :, 0], ink[:, :, 2])
