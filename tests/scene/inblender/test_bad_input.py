"""Bad input inside Blender: exit 2 and a result whose error names the file, object or frame and
says what is wrong; nothing written."""

from __future__ import annotations

import pytest

EXPECTED = {
    # run: (words the error holds, the field that names the culprit, its value's ending)
    "unreadable_scene": (["Blender cannot read it"], "path", "garbage.blend"),
    "missing_scene": (["no such scene file"], "path", ".gone.blend"),
    "no_camera": (["no active camera"], None, None),
    "camera_missing": (["no such object", "Camera"], "object", "Nope"),
    "object_missing": (["not a geometry object", "Floor", "Wall"], "object", "Nope"),
    "light_missing": (["no such light", "W_x"], "object", "nope"),
    "painting_missing": (["painting T0", "no such file"], "path", ".gone.exr"),
    "painting_unreadable": (["painting T0", "cannot read it as an image"], "path", "garbage.png"),
    "painting_aspect": (["painting T0 is 100x40", "1%"], "path", "wide.exr"),
    "reflection_range": (["reflection 1.5", "[0, 1]"], "object", "Floor"),
    "colourspace": (["colour space 'Bogus Space'", "sRGB", "Non-Color"], "path", "mirror.exr"),
    "sticky_camera": (["no such object", "projection camera"], "object", "Nope"),
}


@pytest.mark.parametrize("run", EXPECTED)
def test_bad_input_is_exit_2_with_a_named_message(rendered, run):
    words, field, value = EXPECTED[run]
    result = rendered.result("bad", run)
    assert rendered.code("bad", run) == 2, result
    assert result["ok"] is False and result["detail"] is None
    for word in words:
        assert word in result["error"], result["error"]
    if field is not None:
        assert str(result[field]).endswith(value), result
        assert value in result["error"]
    out = rendered.folder("bad", run) / "out"
    assert not out.exists() or not any(p.is_file() for p in out.rglob("*")), "something was written"
