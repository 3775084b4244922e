"""Blender 3.4 reads the proxy registered to the masks: the ID render of the glTF (each object
emitting its own colour, Cycles, one sample at each pixel centre) is the masks in depth order,
and the .blend keeps the camera at the masks' resolution."""

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from bary_comp.proxy import ProxyOptions, blend, build_proxy
from bary_comp.proxy.gltf import write_glb
from tests.environment import unavailable
from tests.proxy.helpers import boundary_band, expected_ids, write_masks

HERE = Path(__file__).resolve().parent


@pytest.fixture
def blender():
    found = shutil.which("blender")
    if found is None:
        unavailable("Blender is not installed (apt-get install blender)")
    return found


def _run(blender, script, *args):
    result = subprocess.run(
        [blender, "-b", "--factory-startup", "--python-exit-code", "3", "--python", str(script), "--", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    return result.stdout


@pytest.mark.slow
@pytest.mark.parametrize("camera", ["perspective", "orthographic"])
def test_the_id_render_in_blender_is_the_masks(tmp_path, blender, pond, pond_masks, camera):
    if camera == "orthographic":
        options = ProxyOptions(
            order=pond.names, objects={o.name: o.settings for o in pond.objects}, orthographic=True, tilt_deg=25
        )
        pond = build_proxy(write_masks(tmp_path / "masks", pond_masks), options)
    glb = tmp_path / "proxy.glb"
    write_glb(pond, glb)
    image = tmp_path / "id.exr"
    _run(blender, HERE / "blender_id_render.py", glb, blend.SCRIPT.parent, image)
    pixels = oiio.ImageBuf(str(image)).get_pixels(oiio.FLOAT)
    assert pixels.shape[:2] == (60, 96)
    ids = np.round(pixels[:, :, 0] * 16).astype(int) - 1
    expected = expected_ids([pond_masks[n] for n in pond.names])
    wrong = ids != expected
    near_outline = np.zeros_like(wrong)
    for mask in pond_masks.values():
        near_outline |= boundary_band(mask, 1)
    assert not (wrong & ~near_outline).any()  # outline error within a pixel ...
    assert wrong.sum() <= 2  # ... and binary masks' outlines land between pixel centres


@pytest.mark.slow
def test_the_blend_keeps_objects_camera_and_resolution(tmp_path, blender, pond):
    glb = tmp_path / "proxy.glb"
    write_glb(pond, glb)
    target = tmp_path / "proxy.blend"
    blend.write_blend(glb, target, blender=blender)
    assert target.exists() and not [p for p in os.listdir(tmp_path) if p.startswith(".bctmp")]
    check = tmp_path / "check.py"
    check.write_text(
        "import bpy\n"
        "s = bpy.context.scene\n"
        "print('RESULT', s.camera.name, s.render.resolution_x, s.render.resolution_y, "
        "sorted(o.name for o in s.objects if o.type == 'MESH'), "
        "bpy.data.objects['pond'].get('bary_reflection'))\n"
    )
    result = subprocess.run(
        [blender, "-b", str(target), "--factory-startup", "--python-exit-code", "3", "--python", str(check)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    line = next(x for x in result.stdout.splitlines() if x.startswith("RESULT"))
    assert line == "RESULT Camera 96 60 ['ball', 'pond', 'reed'] 0.6"
