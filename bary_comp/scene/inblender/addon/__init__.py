"""The Blender add-on: a panel in the 3D view's sidebar, property groups on the scene and on each
object, and two operators, ``bary_comp.render_passes`` (the scene's T0, T1 and W passes, rendered
by main.py, the script bary-comp runs, on a saved copy of the file) and ``bary_comp.composite``
(bary-comp's command line on those passes, in a process of its own: Blender's numpy is not
bary-comp's)."""

from __future__ import annotations

import bpy

from . import operators, panel, properties

CLASSES = (
    properties.BaryCompPreferences,
    properties.BaryCompObject,
    properties.BaryCompScene,
    operators.RenderPasses,
    operators.Composite,
    panel.ScenePanel,
    panel.ObjectPanel,
)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    properties.attach()


def unregister() -> None:
    properties.detach()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
