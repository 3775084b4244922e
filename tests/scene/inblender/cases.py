"""The test scenes, their paintings and the requests rendered from them, in one place: the
Blender side builds the scenes from these descriptions (scenes.py) and the tests compute their
references from the same numbers (geometry.py).

Renders that compare with a reference per pixel centre use a pixel filter of 0.01 px (every
sample at the pixel's centre), so the reference needs no filter; the registration case keeps
Blender's default 1.5 px filter, whose symmetry keeps edges in place.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from tests.scene.inblender import geometry as geo

SAMPLE_SCENE = Path(__file__).resolve().parents[3] / "sample_sequences" / "scene" / "still-life.blend"

RIGHT = math.pi / 2
POINT_FILTER = 0.01

# --- the mirror floor: a wall emitting the projected painting, seen directly and in the floor
MIRROR_CAMERA = geo.Camera((0.0, -6.0, 1.5), (math.radians(80), 0.0, 0.0), 96, 54)
MIRROR_WALL_Y = 6.0
MIRROR = {
    "resolution": [96, 54],
    "cameras": [{"name": "Camera", "location": MIRROR_CAMERA.location, "rotation": MIRROR_CAMERA.rotation}],
    "objects": [
        {"name": "Floor", "kind": "plane", "size": [40, 40], "properties": {"bary_reflection": 0.25}},
        {
            "name": "Wall",
            "kind": "plane",
            "size": [20, 10],
            "location": [0, MIRROR_WALL_Y, 5],
            "rotation": [RIGHT, 0, 0],
        },
    ],
}

# --- a mirror floor reflecting the backdrop: the camera looks level, so a reflected ray's
# direction projects to the pixel mirrored about the horizon (the frame's middle row)
SKY_CAMERA = geo.Camera((0.0, -6.0, 1.5), (RIGHT, 0.0, 0.0), 96, 54)
MIRROR_SKY = {
    "resolution": [96, 54],
    "cameras": [{"name": "Camera", "location": SKY_CAMERA.location, "rotation": SKY_CAMERA.rotation}],
    "objects": [{"name": "Floor", "kind": "plane", "size": [1000, 1000]}],
}

# --- a Lambertian sphere under a sun of strength pi, seen by an orthographic camera
SPHERE_CAMERA = geo.Camera((0.0, -5.0, 0.0), (RIGHT, 0.0, 0.0), 64, 64, ortho_scale=2.4)
SUN_TOWARDS = tuple(np.array([0.4, -0.8, 0.45]) / np.linalg.norm([0.4, -0.8, 0.45]))
SPHERE_COLOUR = (0.8, 0.5, 0.25)
SPHERE = {
    "resolution": [64, 64],
    "cameras": [
        {
            "name": "Camera",
            "location": SPHERE_CAMERA.location,
            "rotation": SPHERE_CAMERA.rotation,
            "ortho_scale": SPHERE_CAMERA.ortho_scale,
        }
    ],
    "objects": [{"name": "Ball", "kind": "sphere", "radius": 1.0, "segments": 128, "rings": 64}],
    "lights": [{"name": "sun", "type": "SUN", "strength": math.pi, "towards": SUN_TOWARDS}],
}

# --- several lights and an emitting world on a sphere and a floor
LIGHTS = {
    "resolution": [64, 36],
    "cameras": [{"name": "Camera", "location": (0, -7, 2.5), "rotation": (math.radians(75), 0, 0)}],
    "objects": [
        {"name": "Ball", "kind": "sphere", "radius": 1.0, "location": [0, 0, 1], "segments": 32, "rings": 16},
        {"name": "Floor", "kind": "plane", "size": [20, 20], "properties": {"bary_reflection": 0.3}},
    ],
    "lights": [
        {"name": "key", "type": "SUN", "strength": 2.0, "towards": (0.5, -0.5, 0.7)},
        {"name": "fill lamp", "type": "POINT", "strength": 300.0, "location": (-3, -2, 4), "colour": (0.5, 0.7, 1.0)},
    ],
    "world": {"colour": (0.2, 0.25, 0.3), "strength": 1.0},
}

# --- registration: a checker painting over a plane, a sphere, a box and the backdrop
REG_SIZE = (96, 54)
REG_CELL = (12, 9)  # checker cell, pixels (x, y)
REG_CAMERAS = {
    "Camera": {"location": (0, -8, 0), "rotation": (RIGHT, 0, 0), "lens": 35.0, "shift": (0.08, -0.05)},
    "Ortho": {"location": (0.3, -8, 0.2), "rotation": (RIGHT, 0, 0), "ortho_scale": 6.0, "shift": (-0.05, 0.1)},
}
REGISTRATION = {
    "resolution": list(REG_SIZE),
    "cameras": [{"name": name, **spec, "active": name == "Camera"} for name, spec in REG_CAMERAS.items()],
    "objects": [
        {"name": "Back", "kind": "plane", "size": [7, 4], "location": [0.5, 4, 0], "rotation": [RIGHT, 0, 0]},
        {"name": "Ball", "kind": "sphere", "radius": 1.0, "location": [0.6, 0, 0.2]},
        {
            "name": "Box",
            "kind": "box",
            "min": [-0.6, -0.6, -0.6],
            "max": [0.6, 0.6, 0.6],
            "location": [-1.8, 1, -0.4],
            "rotation": [0.5, 0.3, 0.6],
        },
    ],
}

# --- a glass slab over a wall: the painting seen through it shifts by Snell's law
SLAB_CAMERA = geo.Camera((0.0, 0.0, 10.0), (0.0, 0.0, 0.0), 96, 54)
SLAB_TOP, SLAB_BOTTOM, SLAB_IOR = 4.0, 1.0, 1.5
SLAB = {
    "resolution": [96, 54],
    "cameras": [{"name": "Camera", "location": SLAB_CAMERA.location, "rotation": SLAB_CAMERA.rotation}],
    "objects": [
        {"name": "Wall", "kind": "plane", "size": [30, 30]},
        {"name": "Slab", "kind": "box", "min": [-10, -10, SLAB_BOTTOM], "max": [0, 10, SLAB_TOP]},
    ],
}

# --- sticky projection: a card that moves 8 px and a sheet that stretches 1.5 times along x
STICKY_CAMERA = geo.Camera((0.0, 0.0, 10.0), (0.0, 0.0, 0.0), 64, 64, ortho_scale=4.0)
STICKY_MOVE_PX = 8  # 0.5 units at 16 px per unit
STICKY_STRETCH = 1.5
STICKY = {
    "resolution": [64, 64],
    "frames": [1, 2],
    "cameras": [
        {"name": "Camera", "location": STICKY_CAMERA.location, "rotation": STICKY_CAMERA.rotation, "ortho_scale": 4.0}
    ],
    "objects": [
        {
            "name": "Card",
            "kind": "plane",
            "size": [1.6, 1.0],
            "cuts": 4,
            "keys": [{"frame": 1, "location": [-0.6, 0.9, 0]}, {"frame": 2, "location": [-0.1, 0.9, 0]}],
        },
        {
            "name": "Sheet",
            "kind": "plane",
            "size": [1.5, 1.0],
            "cuts": 6,
            "location": [0, -0.9, 0],
            "stretch": {"scale": [STICKY_STRETCH, 1, 1], "values": [[1, 0.0], [2, 1.0]]},
        },
    ],
}

# --- objects drawn through a collection instance: an emitting tile with an area light over it,
# in a collection outside the scene, instanced twice; the T pass replaces their look all the same
INSTANCED = {
    "resolution": [64, 64],
    "cameras": [{"name": "Camera", "location": (0, 0, 10), "rotation": (0, 0, 0), "ortho_scale": 4.0}],
    "objects": [
        {"name": "Ground", "kind": "plane", "size": [4, 4]},
        {
            "name": "Tile",
            "kind": "plane",
            "size": [0.8, 0.8],
            "location": [0, 0, 0.5],
            "collection": "Props",
            "emission": [5, 0, 0],
        },
    ],
    "lights": [{"name": "lamp", "type": "AREA", "strength": 500.0, "location": (0, 0, 2), "collection": "Props"}],
    "instances": [
        {"name": "Props A", "collection": "Props", "location": [-1, 0, 0]},
        {"name": "Props B", "collection": "Props", "location": [1, 0.5, 0]},
    ],
}

# --- other scene formats, and a scene without a camera
FORMATS = {**MIRROR, "export": ["glb", "obj", "fbx"]}
NO_CAMERA = {"resolution": [32, 18], "objects": [{"name": "Floor", "kind": "plane", "size": [4, 4]}]}
USDA = """#usda 1.0
(
    upAxis = "Z"
)
def Xform "World"
{
    def Mesh "Tile"
    {
        int[] faceVertexCounts = [4]
        int[] faceVertexIndices = [0, 1, 2, 3]
        point3f[] points = [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)]
    }
    def Camera "View"
    {
        double3 xformOp:translate = (0, 0, 5)
        uniform token[] xformOpOrder = ["xformOp:translate"]
    }
}
"""

# the lights scene with its key light brighter, and with its ball raised: one digest changes each
LIGHTS_RELIT = {**LIGHTS, "lights": [{**LIGHTS["lights"][0], "strength": 3.0}, LIGHTS["lights"][1]]}
LIGHTS_MOVED = {**LIGHTS, "objects": [{**LIGHTS["objects"][0], "location": [0, 0, 1.2]}, LIGHTS["objects"][1]]}

SCENES = {
    "instanced": INSTANCED,
    "mirror_sky": MIRROR_SKY,
    "lights_relit": LIGHTS_RELIT,
    "lights_moved": LIGHTS_MOVED,
    "mirror": MIRROR,
    "sphere": SPHERE,
    "lights": LIGHTS,
    "registration": REGISTRATION,
    "slab": SLAB,
    "sticky": STICKY,
    "formats": FORMATS,
    "nocamera": NO_CAMERA,
}


def checker(width: int, height: int, cell: tuple[int, int]) -> np.ndarray:
    y, x = np.mgrid[0:height, 0:width]
    on = ((x // cell[0]) + (y // cell[1])) % 2 == 0
    return np.repeat(on[..., None], 3, axis=-1).astype(np.float32)


def paintings() -> dict[str, np.ndarray]:
    """Every painting, float32 H x W x 3 linear values (row 0 the top)."""
    return {
        "mirror": geo.smooth_painting(192, 108, period_px=24.0),  # twice the frame's size
        "mirror_t1": 1.0 - geo.smooth_painting(96, 54, period_px=20.0),
        "checker": checker(*REG_SIZE, REG_CELL),
        "checker_portrait": checker(REG_SIZE[1], REG_SIZE[0], (REG_CELL[1], REG_CELL[0])),
        "slab": geo.smooth_painting(96, 54, period_px=12.0),
        "sticky": geo.smooth_painting(64, 64, period_px=16.0),
        "wide": geo.smooth_painting(100, 40),
    }


def write_exr(path: Path, pixels: np.ndarray) -> None:
    import OpenImageIO as oiio

    out = oiio.ImageOutput.create(str(path))
    spec = oiio.ImageSpec(pixels.shape[1], pixels.shape[0], pixels.shape[2], oiio.FLOAT)
    out.open(str(path), spec)
    out.write_image(np.ascontiguousarray(pixels, dtype=np.float32))
    out.close()


def write_png(path: Path, pixels: np.ndarray) -> None:
    from PIL import Image

    Image.fromarray(np.round(pixels * 255).astype(np.uint8)).save(path)


def read_exr(path: Path) -> np.ndarray:
    import OpenImageIO as oiio

    image = oiio.ImageInput.open(str(path))
    assert image is not None, oiio.geterror()
    try:
        assert str(image.spec().format) == "half", f"{path} is {image.spec().format}, not half"
        return image.read_image(format=oiio.FLOAT)
    finally:
        image.close()


def _request(scene: Path, out: Path, passes: list[dict], paintings: dict, **fields) -> dict:
    request = {
        "protocol": 1,
        "action": "render",
        "scene": str(scene),
        "frames": [1],
        "render": {"engine": "cycles", "samples": 64, "pixel_filter_px": POINT_FILTER, "threads": 2},
        "paintings": paintings,
        "passes": passes,
        "output": {"dir": str(out)},
    }
    for key, value in fields.items():
        if key == "render":
            request["render"] = {**request["render"], **value}
        else:
            request[key] = value
    return request


def _t(name: str, painting: str | None = None) -> dict:
    return {"name": name, "kind": "painting", "painting": painting or name}


def _w(name: str, lights=None, world=True) -> dict:
    return {"name": name, "kind": "weight", "lights": lights, "world": world}


def runs(root: Path, files: dict[str, Path]) -> dict[tuple[str, str], dict]:
    """Every request, by (case, run)."""

    def scene(name: str) -> Path:
        return root / "scenes" / f"{name}.blend"

    def out(case: str, run: str) -> Path:
        return root / case / run / "out"

    def painting(key: str, colourspace: str = "Linear") -> dict:
        return {"path": str(files[key]), "colourspace": colourspace}

    t0 = [_t("T0")]
    requests = {
        ("mirror", "constant"): _request(
            scene("mirror"),
            out("mirror", "constant"),
            [_t("T0"), _t("T1")],
            {"T0": painting("mirror"), "T1": painting("mirror_t1", "Linear Rec.709 (sRGB)")},
            objects={"Floor": {"reflection": 0.6}, "Wall": {}},
        ),
        ("mirror", "fresnel"): _request(
            scene("mirror"),
            out("mirror", "fresnel"),
            t0,
            {"T0": painting("mirror")},
            objects={"Floor": {"fresnel": True, "ior": 1.33}},
        ),
        ("mirror", "sky"): _request(
            scene("mirror_sky"),
            out("mirror", "sky"),
            t0,
            {"T0": painting("mirror")},
            objects={"Floor": {"reflection": 1.0}},
        ),
        ("instanced", "T0"): _request(
            scene("instanced"),
            out("instanced", "T0"),
            [_t("T0"), _w("W")],
            {"T0": painting("sticky")},
            objects={"Ground": {"reflection": 0.5}},
        ),
        ("sphere", "W"): _request(
            scene("sphere"), out("sphere", "W"), [_w("W")], {}, objects={"Ball": {"colour": list(SPHERE_COLOUR)}}
        ),
        ("lights", "parts"): _request(
            scene("lights"),
            out("lights", "parts"),
            [
                _w("W"),
                _w("W_key", ["key"], False),
                _w("W_fill", ["fill lamp"], False),
                _w("W_world", [], True),
                _w("W_lamps", ["key", "fill lamp"], False),
            ],
            {},
            objects={"Floor": {"reflection": 0.3}},
            render={"samples": 16, "pixel_filter_px": 1.5},
        ),
        ("lights", "own"): _request(
            scene("lights"),
            out("lights", "own"),
            [
                {**_t("T0"), "frames": [1], "samples": 2},
                {**_w("W"), "samples": 8},
                {**_w("W_key", ["key"], False), "samples": 8},
                {**_w("W_fill", ["fill lamp"], False), "samples": 2, "frames": [2]},
            ],
            {"T0": painting("slab")},
            frames=[1, 2],
            render={"pixel_filter_px": 1.5},  # as the parts run's, whose noise the test compares
        ),
        ("registration", "perspective"): _request(
            scene("registration"),
            out("registration", "perspective"),
            t0,
            {"T0": painting("checker_png", "Non-Color")},
            render={"samples": 16, "pixel_filter_px": 1.5},
        ),
        ("registration", "ortho"): _request(
            scene("registration"),
            out("registration", "ortho"),
            t0,
            {"T0": painting("checker_png", "Non-Color")},
            camera="Ortho",
            render={"samples": 16, "pixel_filter_px": 1.5},
        ),
        ("registration", "portrait"): _request(
            scene("registration"),
            out("registration", "portrait"),
            t0,
            {"T0": painting("checker_portrait_png", "Non-Color")},
            resolution=[REG_SIZE[1], REG_SIZE[0]],
            render={"samples": 16, "pixel_filter_px": 1.5},
        ),
        ("registration", "transparent"): _request(
            scene("registration"),
            out("registration", "transparent"),
            t0,
            {"T0": painting("checker_png", "Non-Color")},
            backdrop="transparent",
        ),
        ("slab", "glass"): _request(
            scene("slab"),
            out("slab", "glass"),
            t0,
            {"T0": painting("slab")},
            objects={"Slab": {"transmission": 1.0, "ior": SLAB_IOR}},
        ),
        ("sticky", "sticky"): _request(
            scene("sticky"),
            out("sticky", "sticky"),
            t0,
            {"T0": painting("sticky")},
            frames=[1, 2],
            projection={"mode": "sticky", "camera": "Camera", "frame": 1},
        ),
        ("sticky", "camera"): _request(
            scene("sticky"), out("sticky", "camera"), t0, {"T0": painting("sticky")}, frames=[1, 2]
        ),
    }
    for run, request in bad_requests(scene, out, painting, files).items():
        requests[("bad", run)] = request
    for suffix in ("blend", "glb", "obj", "fbx"):
        requests[("formats", suffix)] = {
            "protocol": 1,
            "action": "describe",
            "scene": str(root / "scenes" / f"formats.{suffix}"),
            "frames": [1],
        }
    for run, name in (
        ("lights", "lights"),
        ("again", "lights"),
        ("relit", "lights_relit"),
        ("moved", "lights_moved"),
        ("sticky", "sticky"),
    ):
        requests[("digests", run)] = {"protocol": 1, "action": "describe", "scene": str(scene(name)), "frames": [1, 2]}
    # the sample's still scene, whose sphere's corner normals 3.4 computes differently call to call
    requests[("digests", "still")] = {
        "protocol": 1,
        "action": "describe",
        "scene": str(SAMPLE_SCENE),
        "frames": [1, 2, 3, 4, 5, 6],
    }
    requests[("formats", "usda")] = {"protocol": 1, "action": "describe", "scene": str(files["usda"]), "frames": [1]}
    return requests


def bad_requests(scene, out, painting, files) -> dict[str, dict]:
    """Requests each with one thing wrong (what tests/scene/inblender/test_bad_input.py expects)."""

    def mirror(run: str, **fields) -> dict:
        paintings = fields.pop("paintings", {"T0": painting("mirror")})
        passes = fields.pop("passes", [_t("T0")])
        return _request(scene("mirror"), out("bad", run), passes, paintings, **fields)

    return {
        "unreadable_scene": {**mirror("unreadable_scene"), "scene": str(files["garbage_blend"])},
        "missing_scene": {**mirror("missing_scene"), "scene": str(files["garbage_blend"]) + ".gone.blend"},
        "no_camera": {**mirror("no_camera"), "scene": str(scene("nocamera"))},
        "camera_missing": mirror("camera_missing", camera="Nope"),
        "object_missing": mirror("object_missing", objects={"Nope": {"reflection": 0.5}}),
        "light_missing": mirror("light_missing", passes=[_w("W_x", ["nope"], False)]),
        "painting_missing": mirror("painting_missing", paintings={"T0": {"path": str(files["mirror"]) + ".gone.exr"}}),
        "painting_unreadable": mirror("painting_unreadable", paintings={"T0": {"path": str(files["garbage_png"])}}),
        "painting_aspect": mirror("painting_aspect", paintings={"T0": painting("wide")}),
        "reflection_range": mirror("reflection_range", objects={"Floor": {"reflection": 1.5}}),
        "colourspace": mirror("colourspace", paintings={"T0": painting("mirror", "Bogus Space")}),
        "sticky_camera": mirror("sticky_camera", projection={"mode": "sticky", "camera": "Nope", "frame": 1}),
    }


def prepare(root: Path, blender: str) -> tuple[list, list[tuple[str, str]]]:
    """Write the paintings and requests under ``root``; the scenes to build and the runs."""
    (root / "scenes").mkdir()
    (root / "paintings").mkdir()
    files: dict[str, Path] = {}
    for key, pixels in paintings().items():
        files[key] = root / "paintings" / f"{key}.exr"
        write_exr(files[key], pixels)
    for key in ("checker", "checker_portrait"):
        files[key + "_png"] = root / "paintings" / f"{key}.png"
        write_png(files[key + "_png"], paintings()[key])
    files["garbage_blend"] = root / "paintings" / "garbage.blend"
    files["garbage_blend"].write_bytes(b"not a blend file" * 8)
    files["garbage_png"] = root / "paintings" / "garbage.png"
    files["garbage_png"].write_bytes(b"not a png" * 8)
    files["usda"] = root / "scenes" / "tile.usda"
    files["usda"].write_text(USDA, encoding="utf-8")
    requests = runs(root, files)
    for (case, run), request in requests.items():
        folder = root / case / run
        folder.mkdir(parents=True)
        (folder / "request.json").write_text(json.dumps(request, indent=1), encoding="utf-8")
    scenes = [[description, str(root / "scenes" / f"{name}.blend")] for name, description in SCENES.items()]
    return scenes, list(requests)
