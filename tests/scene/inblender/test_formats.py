"""Scenes in other formats, imported into an empty scene: glTF (with its extras as the objects'
bary_* properties), OBJ, FBX; USD where the Blender has it, a clear error where it has not."""

from __future__ import annotations

import pytest


@pytest.mark.parametrize("suffix", ["blend", "glb", "obj", "fbx"])
def test_a_scene_file_is_opened_or_imported(rendered, suffix):
    result = rendered.result("formats", suffix)
    assert rendered.code("formats", suffix) == 0, result
    names = {o["name"] for o in result["objects"]}
    assert {"Floor", "Wall"} <= names, names
    assert result["files"] and result["files"][0].endswith(f"formats.{suffix}")
    if suffix in ("blend", "glb", "fbx"):  # OBJ holds no camera
        assert result["camera"] == "Camera" and result["cameras"] == ["Camera"]
    if suffix in ("blend", "glb"):  # glTF extras come back as custom properties
        floor = next(o for o in result["objects"] if o["name"] == "Floor")
        assert floor["properties"] == {"bary_reflection": 0.25}


def test_usd_is_imported_or_refused_with_the_reason(rendered):
    result = rendered.result("formats", "usda")
    code = rendered.code("formats", "usda")
    if rendered.blender.name == "3.4":  # Debian's build has no USD
        assert code == 2 and "without USD" in result["error"] and result["path"].endswith("tile.usda"), result
    else:
        assert code == 0, result
        assert [o["name"] for o in result["objects"]] == ["Tile"]
        assert result["cameras"] == ["View"]
