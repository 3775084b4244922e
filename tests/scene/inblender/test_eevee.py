"""EEVEE, the preview engine: a smoke test that it renders headless through software GL on both
Blenders, that T0 is the painting (every surface seen directly emits it at its own pixel) and
that W comes out (black: the scene has no light). Slow: EEVEE compiles its shaders on the first
frame (10-40 s, minutes on a busy machine), so the scene is the lightless sticky one, 32 x 32."""

from __future__ import annotations

import json
import subprocess

import numpy as np
import pytest

from tests.scene.inblender import cases
from tests.scene.inblender import geometry as geo
from tests.scene.inblender.conftest import MAIN, environment


@pytest.mark.slow
def test_eevee_renders_t0_and_w(rendered, tmp_path):
    painting = geo.smooth_painting(32, 32, period_px=64.0)  # smooth: EEVEE filters 1.5 px wide
    cases.write_exr(tmp_path / "t0.exr", painting)
    request = {
        "protocol": 1,
        "action": "render",
        "scene": str(rendered.root / "scenes" / "sticky.blend"),
        "frames": [1],
        "resolution": [32, 32],
        "render": {"engine": "eevee", "samples": 4},
        "paintings": {"T0": {"path": str(tmp_path / "t0.exr"), "colourspace": "Linear"}},
        "passes": [{"name": "T0", "kind": "painting", "painting": "T0"}, {"name": "W", "kind": "weight"}],
        "output": {"dir": str(tmp_path / "out")},
    }
    (tmp_path / "request.json").write_text(json.dumps(request), encoding="utf-8")
    command = rendered.blender.command(
        MAIN, "--request", str(tmp_path / "request.json"), "--result", str(tmp_path / "r.json")
    )
    proc = subprocess.run(command, capture_output=True, text=True, timeout=900, env=environment())
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    t0 = cases.read_exr(tmp_path / "out" / "T0" / "T0.0001.exr")
    w = cases.read_exr(tmp_path / "out" / "W" / "W.0001.exr")
    assert np.median(np.abs(t0 - painting)) < 0.01 and np.quantile(np.abs(t0 - painting), 0.95) < 0.05
    assert w.shape == (32, 32, 3) and np.all(w == 0)
