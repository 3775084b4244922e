"""The add-on's panels in the 3D view's sidebar (tab "bary-comp"): they lay out properties and
buttons; the operators do the work."""

from __future__ import annotations

from typing import Any

import bpy

from ..passes import GEOMETRY_TYPES


class ScenePanel(bpy.types.Panel):
    bl_idname = "VIEW3D_PT_bary_comp_scene"
    bl_label = "bary-comp passes"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "bary-comp"

    def draw(self, context: Any) -> None:
        settings = context.scene.bary_comp
        layout = self.layout
        column = layout.column()
        for name in ("t0_painting", "t1_painting", "colourspace", "passes_dir"):
            column.prop(settings, name)
        column.separator()
        for name in ("engine", "samples", "projection"):
            column.prop(settings, name)
        if settings.projection == "sticky":
            column.prop(settings, "projection_camera")
            column.prop(settings, "projection_frame")
        column.prop(settings, "lights_separate")
        column.prop(settings, "caustics")
        column.operator("bary_comp.render_passes", icon="RENDER_ANIMATION")
        column.separator()
        column.prop(settings, "output")
        column.operator("bary_comp.composite", icon="NODE_COMPOSITING")


class ObjectPanel(bpy.types.Panel):
    bl_idname = "VIEW3D_PT_bary_comp_object"
    bl_label = "bary-comp object"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "bary-comp"

    @classmethod
    def poll(cls, context: Any) -> bool:
        return context.object is not None and context.object.type in GEOMETRY_TYPES

    def draw(self, context: Any) -> None:
        look = context.object.bary_comp
        column = self.layout.column()
        column.label(text=context.object.name)
        for name in ("reflection", "transmission", "ior", "fresnel", "colour"):
            column.prop(look, name)
