"""Inside Blender: install the add-on's zip, enable it, set a scene up through its properties, run
its two operators, disable it; what happened goes to a JSON report. Run by test_addon.py."""

import json
import os
import runpy
import sys

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))


def install(zip_path, top):
    if bpy.app.version >= (4, 2, 0):
        bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
        return "bl_ext.user_default.bary_comp_scene"
    bpy.ops.preferences.addon_install(filepath=zip_path)
    bpy.ops.preferences.addon_enable(module=top)
    return top


def main(job_path):
    with open(job_path, encoding="utf-8") as handle:
        job = json.load(handle)
    report = {}
    runpy.run_path(os.path.join(HERE, "scenes.py"))["build"](job["scene"], job["blend"])
    module = install(job["zip"], job["top"])
    report["enabled"] = module in bpy.context.preferences.addons
    report["panel"] = hasattr(bpy.types, "VIEW3D_PT_bary_comp_scene")
    bpy.ops.wm.open_mainfile(filepath=job["blend"])
    scene = bpy.context.scene
    settings = scene.bary_comp
    settings.t0_painting, settings.t1_painting = job["t0"], job["t1"]
    settings.colourspace = "Linear"
    settings.passes_dir = job["passes"]
    settings.samples = 4
    settings.lights_separate = True
    settings.output = job["output"]
    floor, ball = bpy.data.objects["Floor"], bpy.data.objects["Ball"]
    report["floor_reflection_read"] = floor.bary_comp.reflection  # the scene's own bary_reflection
    ball.bary_comp.reflection = 0.5
    ball.bary_comp.colour = (0.9, 0.8, 0.7)
    report["ball_properties"] = {
        k: (list(v) if hasattr(v, "__len__") else v)
        for k, v in ball.items()
        if k.startswith("bary_") and k != "bary_comp"
    }
    bpy.context.preferences.addons[module].preferences.bary_comp_path = job["bary_comp"]
    report["render_passes"] = sorted(bpy.ops.bary_comp.render_passes())
    report["composite"] = sorted(bpy.ops.bary_comp.composite())
    bpy.ops.preferences.addon_disable(module=module)
    report["panel_after_disable"] = hasattr(bpy.types, "VIEW3D_PT_bary_comp_scene")
    with open(job["report"], "w", encoding="utf-8") as handle:
        json.dump(report, handle)


if __name__ == "__main__":
    main(sys.argv[-1])
