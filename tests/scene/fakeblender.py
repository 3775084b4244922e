"""A stand-in for Blender that speaks the scene script's protocol (docs/scene-protocol.md), for the
tests of everything around Blender: started as ``fakeblender.py MAIN --request R --result S`` (a
``--blender-python`` wrapper calls it so), it reads a "scene" that is a JSON file saying what
describe answers and how each pass's frames look, writes flat EXR frames (under a temporary name,
renamed), prints the events, and logs every frame it renders to ``$FAKE_BLENDER_LOG`` so a test
can tell what was rendered. The scene may ask it to die (a signal) at a pass and frame, to fail
with bad input (exit 2) or an exception (exit 3), or to sleep per frame.

Pixel values: T0 = 0.2, T1 = 0.8 (a light's own T1: 0.9), W = the scene's ``w`` of that frame
(0.5 unless given), each light's W an equal share of W (and the world's share when it emits).
"""

from __future__ import annotations

import json
import os
import signal
import sys
import time

import numpy as np
import OpenImageIO as oiio

PASS_VALUES = {"T0": 0.2, "T1": 0.8}


def _write_exr(path: str, value: float, width: int, height: int) -> None:
    folder, name = os.path.split(path)
    os.makedirs(folder, exist_ok=True)
    tmp = os.path.join(folder, "." + name.replace(".exr", ".tmp.exr"))
    spec = oiio.ImageSpec(width, height, 3, oiio.HALF)
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(tmp)
    out.open(tmp, spec)
    out.write_image(np.full((height, width, 3), value, np.float32))
    out.close()
    os.replace(tmp, path)


def _per_frame(value, frame: int, default):
    if isinstance(value, dict):
        return value.get(str(frame), default)
    return default if value is None else value


def describe(scene: dict, request: dict) -> dict:
    frames = request["frames"] or list(range(scene["frame_start"], scene["frame_end"] + 1))
    return {
        "protocol": 1,
        "ok": True,
        "blender": scene.get("blender", "9.9.9"),
        "features": {"light_groups": True, "usd": False, "eevee": "BLENDER_EEVEE"},
        "frame_start": scene["frame_start"],
        "frame_end": scene["frame_end"],
        "fps": scene.get("fps", 24.0),
        "resolution": scene["resolution"],
        "camera": scene.get("camera", "Camera"),
        "cameras": scene.get("cameras", ["Camera"]),
        "objects": scene.get("objects", [{"name": "Floor", "type": "MESH", "properties": {}}]),
        "lights": scene.get("lights", [{"name": "key", "type": "SUN"}]),
        "world_emits": scene.get("world_emits", False),
        "digests": {
            "geometry": {str(f): str(_per_frame(scene.get("geometry"), f, "g")) for f in frames},
            # W's values follow "w": they are part of what the lights give
            "lighting": {
                str(f): f"{_per_frame(scene.get('lighting'), f, 'l')}|{_per_frame(scene.get('w'), f, 0.5)}"
                for f in frames
            },
        },
    }


def _value(scene: dict, entry: dict, frame: int) -> float:
    if entry["kind"] == "painting":
        return PASS_VALUES.get(entry["name"], 0.9)
    w = float(_per_frame(scene.get("w"), frame, 0.5))
    if entry["lights"] is None:
        return w
    parts = len(scene.get("lights", [{"name": "key"}])) + (1 if scene.get("world_emits") else 0)
    return w / parts


def render(scene: dict, request: dict) -> dict:
    width, height = request["resolution"]
    out = request["output"]["dir"]
    log = os.environ.get("FAKE_BLENDER_LOG")
    written: dict[str, list[int]] = {}
    die = scene.get("die") or {}
    for entry in request["passes"]:
        name = entry["name"]
        frames = entry.get("frames", request["frames"])
        assert set(frames) <= set(request["frames"]), (frames, request["frames"])
        samples = entry.get("samples", request["render"]["samples"])
        print("@bary-comp " + json.dumps({"event": "pass", "pass": name, "frames": len(frames)}), flush=True)
        for frame in frames:
            print(f"Fra:{frame} Mem:12.00M | Rendering {name}", flush=True)
            if die.get("pass") == name and die.get("frame") == frame:
                os.kill(os.getpid(), signal.SIGSEGV if die.get("signal") is None else die["signal"])
            time.sleep(float(scene.get("sleep", 0)))
            _write_exr(os.path.join(out, name, f"{name}.{frame:04d}.exr"), _value(scene, entry, frame), width, height)
            if log:
                with open(log, "a", encoding="utf-8") as f:
                    f.write(json.dumps({"pass": name, "frame": frame, "samples": samples}) + "\n")
            written.setdefault(name, []).append(frame)
            event = {"event": "frame", "pass": name, "frame": frame, "seconds": 0.01}
            print("@bary-comp " + json.dumps(event), flush=True)
    return {"protocol": 1, "ok": True, "blender": scene.get("blender", "9.9.9"), "written": written}


def main(argv: list[str]) -> int:
    args = dict(zip(argv[1::2], argv[2::2], strict=False))  # argv[0] is main.py's path
    with open(args["--request"], encoding="utf-8") as f:
        request = json.load(f)
    with open(request["scene"], encoding="utf-8") as f:
        scene = json.load(f)
    result_path = args["--result"]
    print("Blender 9.9.9 (fake) starting", flush=True)
    if scene.get("bad_input"):
        error = {"protocol": 1, "ok": False, "error": scene["bad_input"], "path": request["scene"], "frame": None}
        with open(result_path, "w", encoding="utf-8") as f:
            json.dump(error, f)
        return 2
    if scene.get("script_error") and request["action"] == "render":
        failure = {"protocol": 1, "ok": False, "error": "KeyError: 'x'", "detail": "Traceback (most recent call last)"}
        with open(result_path, "w", encoding="utf-8") as f:
            json.dump(failure, f)
        return 3
    result = describe(scene, request) if request["action"] == "describe" else render(scene, request)
    with open(result_path, "w", encoding="utf-8") as f:
        json.dump(result, f)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
