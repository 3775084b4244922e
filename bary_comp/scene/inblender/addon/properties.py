"""The add-on's settings: the preferences (where bary-comp is), the scene's (paintings, passes
folder, render settings) and each object's, which are views onto the object's ``bary_*`` custom
properties, the very keys ``bary-comp scene`` and glTF extras use: there is one copy of them."""

from __future__ import annotations

from typing import Any

import bpy

# the add-on's module name: bary_comp_scene (3.4), bl_ext.<repository>.bary_comp_scene (4.2+)
ADDON = __name__.rsplit(".addon", 1)[0]

DEFAULTS: dict[str, Any] = {
    "reflection": 0.0,
    "transmission": 0.0,
    "ior": 1.45,
    "fresnel": False,
    "colour": (1.0, 1.0, 1.0),
}


def _getter(key: str):
    def get(self) -> Any:
        value = self.id_data.get("bary_" + key, DEFAULTS[key])
        if key == "colour":
            value = list(value) if hasattr(value, "__len__") else [float(value)] * 3
            return value if len(value) == 3 else list(DEFAULTS[key])
        return bool(value) if key == "fresnel" else float(value)

    return get


def _setter(key: str):
    def set(self, value: Any) -> None:
        self.id_data["bary_" + key] = [float(v) for v in value] if key == "colour" else value

    return set


class BaryCompPreferences(bpy.types.AddonPreferences):
    bl_idname = ADDON

    bary_comp_path: bpy.props.StringProperty(  # type: ignore[valid-type]
        name="bary-comp",
        description="The bary-comp command (a path, or a name on PATH) the Composite button runs",
        default="bary-comp",
        subtype="FILE_PATH",
    )

    def draw(self, context: Any) -> None:
        self.layout.prop(self, "bary_comp_path")


class BaryCompObject(bpy.types.PropertyGroup):
    """One object's look: the ``bary_reflection`` ... custom properties, edited in place."""

    reflection: bpy.props.FloatProperty(  # type: ignore[valid-type]
        name="Reflection",
        description="k_s: the perfect mirror's share",
        min=0.0,
        max=1.0,
        get=_getter("reflection"),
        set=_setter("reflection"),
    )
    transmission: bpy.props.FloatProperty(  # type: ignore[valid-type]
        name="Transmission",
        description="t: the refraction's share",
        min=0.0,
        max=1.0,
        get=_getter("transmission"),
        set=_setter("transmission"),
    )
    ior: bpy.props.FloatProperty(  # type: ignore[valid-type]
        name="IOR",
        description="eta, the index of refraction (> 0)",
        min=0.01,
        soft_max=3.0,
        get=_getter("ior"),
        set=_setter("ior"),
    )
    fresnel: bpy.props.BoolProperty(  # type: ignore[valid-type]
        name="Fresnel",
        description="Weigh the mirror by Fresnel's term of the IOR instead of Reflection",
        get=_getter("fresnel"),
        set=_setter("fresnel"),
    )
    colour: bpy.props.FloatVectorProperty(  # type: ignore[valid-type]
        name="W colour",
        description="The diffuse albedo in W (linear)",
        subtype="COLOR",
        size=3,
        min=0.0,
        get=_getter("colour"),
        set=_setter("colour"),
    )


SPACES = [
    ("sRGB", "sRGB", "8-bit paintings, sRGB encoded"),
    ("Linear", "Linear", "scene-linear Rec.709"),
    ("Non-Color", "Non-Color", "values as they are"),
]


class BaryCompScene(bpy.types.PropertyGroup):
    t0_painting: bpy.props.StringProperty(name="T0", description="The shadow painting", subtype="FILE_PATH")  # type: ignore[valid-type]
    t1_painting: bpy.props.StringProperty(name="T1", description="The lit painting", subtype="FILE_PATH")  # type: ignore[valid-type]
    colourspace: bpy.props.EnumProperty(name="Colour space", items=SPACES, default="sRGB")  # type: ignore[valid-type]
    passes_dir: bpy.props.StringProperty(  # type: ignore[valid-type]
        name="Passes",
        description="The folder the passes are written to (T0/, T1/, W/ ...)",
        subtype="DIR_PATH",
        default="//passes/",
    )
    engine: bpy.props.EnumProperty(  # type: ignore[valid-type]
        name="Engine", items=[("cycles", "Cycles", ""), ("eevee", "EEVEE", "a preview: screen-space reflections")]
    )
    samples: bpy.props.IntProperty(name="Samples", min=1, default=16)  # type: ignore[valid-type]
    projection: bpy.props.EnumProperty(  # type: ignore[valid-type]
        name="Projection",
        items=[
            ("camera", "Camera", "from the render camera at each frame"),
            ("sticky", "Sticky", "from a camera at a frame: the texture goes with the objects"),
        ],
    )
    projection_camera: bpy.props.PointerProperty(  # type: ignore[valid-type]
        name="From", type=bpy.types.Object, poll=lambda self, obj: obj.type == "CAMERA"
    )
    projection_frame: bpy.props.IntProperty(name="At frame", default=1)  # type: ignore[valid-type]
    lights_separate: bpy.props.BoolProperty(  # type: ignore[valid-type]
        name="A W per light", description="Also W_<light> for each light and W_world, which sum to W"
    )
    caustics: bpy.props.BoolProperty(name="Caustics")  # type: ignore[valid-type]
    output: bpy.props.StringProperty(  # type: ignore[valid-type]
        name="Composite",
        description="What Composite writes (a video or an image sequence)",
        subtype="FILE_PATH",
        default="//comp.mp4",
    )


def attach() -> None:
    bpy.types.Scene.bary_comp = bpy.props.PointerProperty(type=BaryCompScene)
    bpy.types.Object.bary_comp = bpy.props.PointerProperty(type=BaryCompObject)


def detach() -> None:
    del bpy.types.Object.bary_comp
    del bpy.types.Scene.bary_comp
