"""The add-on, installed from its zip (``bary-comp blender-addon``'s) into each Blender (legacy
add-on in 3.4, extension in 5.0), enabled headless, its properties set, its operators run: the
passes rendered through main.py, the composite through bary-comp's command line."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import numpy as np
import OpenImageIO as oiio

from bary_comp.scene.addon import addon_zip
from tests.scene.inblender import cases
from tests.scene.inblender import geometry as geo
from tests.scene.inblender.conftest import HERE, environment

REPO = HERE.parents[2]


def test_the_addon_renders_and_composites(blender, tmp_path):
    zip_path = tmp_path / "bary_comp_scene.zip"
    zip_path.write_bytes(addon_zip())
    top = zipfile.ZipFile(zip_path).namelist()[0].split("/")[0]
    painting = geo.smooth_painting(64, 36)
    cases.write_exr(tmp_path / "t0.exr", painting)
    cases.write_exr(tmp_path / "t1.exr", 1 - painting)
    wrapper = tmp_path / "bary-comp"
    wrapper.write_text(f'#!/bin/sh\nPYTHONPATH="{REPO}" exec "{sys.executable}" -m bary_comp "$@"\n', encoding="utf-8")
    wrapper.chmod(0o755)
    job = {
        "zip": str(zip_path),
        "top": top,
        "scene": cases.LIGHTS,
        "blend": str(tmp_path / "lights.blend"),
        "t0": str(tmp_path / "t0.exr"),
        "t1": str(tmp_path / "t1.exr"),
        "passes": str(tmp_path / "passes"),
        "output": str(tmp_path / "comp" / "c.####.exr"),
        "bary_comp": str(wrapper),
        "report": str(tmp_path / "report.json"),
    }
    (tmp_path / "job.json").write_text(json.dumps(job), encoding="utf-8")
    env = environment()
    for name in ("CONFIG", "SCRIPTS", "DATAFILES", "EXTENSIONS"):  # install into the test's folder only
        (tmp_path / "user" / name).mkdir(parents=True)
        env[f"BLENDER_USER_{name}"] = str(tmp_path / "user" / name)
    proc = subprocess.run(
        blender.command(HERE / "addon_check.py", str(tmp_path / "job.json")),
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    assert proc.returncode == 0 and (tmp_path / "report.json").is_file(), proc.stdout[-3000:] + proc.stderr[-3000:]
    report = json.loads((tmp_path / "report.json").read_text())
    assert report["enabled"] and report["panel"] and not report["panel_after_disable"], report
    assert abs(report["floor_reflection_read"] - 0.3) < 1e-6  # the panel shows the scene's bary_reflection
    properties = report["ball_properties"]  # and what it sets is the bary_* custom properties
    assert sorted(properties) == ["bary_colour", "bary_reflection"] and properties["bary_reflection"] == 0.5
    assert np.allclose(properties["bary_colour"], [0.9, 0.8, 0.7])
    assert report["render_passes"] == ["FINISHED"], proc.stdout[-3000:]
    assert report["composite"] == ["FINISHED"], proc.stdout[-3000:]
    passes = tmp_path / "passes"
    assert sorted(p.name for p in passes.iterdir()) == ["T0", "T1", "W", "W_fill_lamp", "W_key", "W_world"]
    t0, t1, w = (cases.read_exr(passes / n / f"{n}.0001.exr") for n in ("T0", "T1", "W"))
    image = oiio.ImageInput.open(str(tmp_path / "comp" / "c.0001.exr"))
    composite = image.read_image(format=oiio.FLOAT)[..., :3]
    image.close()
    w = np.clip(w, 0, 1)  # bary-comp clamps W by default (--clamp-w)
    assert np.abs(composite - (t1 * w + t0 * (1 - w))).max() < 2e-3
