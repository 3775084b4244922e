"""Builds test scenes and runs many requests through main.py's ``main`` in ONE Blender start.

Inside Blender: ``blender --background --factory-startup --python batch.py -- JOB.json`` or
``<bpy python> batch.py JOB.json``. JOB.json holds ``scenes`` ([description, .blend path]),
``runs`` ([request path, result path]) and ``codes`` (where the exit codes go, as JSON). Each run
is main.py's own ``main`` (the package it loads, its error handling, its exit code), so only the
start-up is shared.
"""

import json
import os
import runpy
import sys

import bpy  # noqa: F401 - the bpy wheel puts mathutils on the path when bpy is imported

HERE = os.path.dirname(os.path.abspath(__file__))
MAIN = os.path.join(HERE, "..", "..", "..", "bary_comp", "scene", "inblender", "main.py")


def run(job_path):
    with open(job_path, encoding="utf-8") as handle:
        job = json.load(handle)
    build = runpy.run_path(os.path.join(HERE, "scenes.py"))["build"]
    for description, path in job["scenes"]:
        build(description, path)
    main = runpy.run_path(os.path.normpath(MAIN), run_name="bary_comp_main")["main"]
    codes = [main(["main.py", "--request", request, "--result", result]) for request, result in job["runs"]]
    with open(job["codes"], "w", encoding="utf-8") as handle:
        json.dump(codes, handle)


if __name__ == "__main__":
    run(sys.argv[-1])
