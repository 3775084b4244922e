"""The scene stage's script: reads a request, describes or renders the scene, writes a result.

Started by bary-comp in one of two ways (docs/scene-protocol.md):

    blender --background --factory-startup --python-exit-code 3 --python main.py -- --request REQ.json --result RES.json
    <bpy venv>/bin/python main.py --request REQ.json --result RES.json

Exit codes: 0 done, 2 bad input (the result's ``error`` names the file, object or frame), 3 an
unexpected exception (its traceback in the result's ``detail``, never as the user's message).
This file loads the package beside it under a name of its own, so the same modules run here, from
bary-comp's source tree and from the add-on's zip.
"""

import importlib.util
import json
import os
import sys
import traceback

PACKAGE = "bary_comp_inblender"


def _arguments(argv: list[str]) -> dict[str, str]:
    args = argv[argv.index("--") + 1 :] if "--" in argv else argv[1:]
    found: dict[str, str] = {}
    for key, value in zip(args[::2], args[1::2]):
        if key in ("--request", "--result"):
            found[key[2:]] = value
    return found


def _package():
    here = os.path.dirname(os.path.abspath(__file__))
    if PACKAGE not in sys.modules:
        spec = importlib.util.spec_from_file_location(
            PACKAGE, os.path.join(here, "__init__.py"), submodule_search_locations=[here]
        )
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[PACKAGE] = module
        spec.loader.exec_module(module)
    return sys.modules[PACKAGE]


def _failed(path: str, message: str, detail: str) -> None:
    """A result written without the package (which could not be loaded)."""
    result = {"protocol": 1, "ok": False, "error": message, "path": None, "object": None, "frame": None}
    with open(path, "w", encoding="utf-8") as handle:
        json.dump({**result, "detail": detail}, handle)


def main(argv: list[str]) -> int:
    args = _arguments(argv)
    if "request" not in args or "result" not in args:
        sys.stderr.write("usage: main.py --request REQUEST.json --result RESULT.json\n")
        return 2
    try:
        _package()
        errors = importlib.import_module(PACKAGE + ".errors")
        protocol = importlib.import_module(PACKAGE + ".protocol")
        actions = importlib.import_module(PACKAGE + ".actions")
    except Exception as exc:  # noqa: BLE001 - an installation that cannot load is reported too
        _failed(args["result"], f"the scene script cannot load: {type(exc).__name__}: {exc}", traceback.format_exc())
        return 3
    try:
        request = protocol.read_request(args["request"])
        result = actions.run(request)
        protocol.write_result(args["result"], result)
        return errors.EXIT_DONE
    except errors.SceneError as exc:
        protocol.write_result(args["result"], protocol.error_result(exc))
        return errors.EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - every other failure is reported, never a bare traceback
        detail = traceback.format_exc()
        error = errors.SceneError(f"unexpected error inside Blender: {type(exc).__name__}: {exc}")
        protocol.write_result(args["result"], protocol.error_result(error, detail))
        return errors.EXIT_UNEXPECTED


if __name__ == "__main__":
    sys.exit(main(sys.argv))
