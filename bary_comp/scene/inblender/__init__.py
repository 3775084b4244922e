"""The scene stage inside Blender: the script bary-comp runs (main.py) and the Blender add-on.

This package imports nothing of bary-comp and nothing outside Blender's Python (``bpy``,
``mathutils``, the standard library). Its modules import each other relatively, so the same files
run from bary-comp's tree (main.py loads them) and as the add-on, zipped as ``bary_comp_scene/``
(docs/scene-protocol.md, "The add-on"). Importing the package itself needs no Blender: bary-comp
finds main.py through it.
"""

import importlib

bl_info = {
    "name": "bary-comp scene passes",
    "author": "bary-comp",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "3D View > Sidebar > bary-comp",
    "description": "Render T0, T1 and W passes of projected paintings, and composite them with bary-comp",
    "category": "Render",
}


def register() -> None:
    # the add-on's modules need bpy: loaded only when Blender registers the add-on
    importlib.import_module(".addon", __name__).register()


def unregister() -> None:
    importlib.import_module(".addon", __name__).unregister()
