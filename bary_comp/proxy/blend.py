"""The proxy as a .blend, through Blender: ``blender_script.py`` imports the glTF into an empty
scene, makes its camera the scene's at the masks' resolution and saves. Blender runs in its own
process (its crash is an error here, not a dead bary-comp); the scene stage's driver will run the
same script once it lands, so this is the one place that starts it."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

from bary_comp.errors import InputError, RenderError
from bary_comp.io.tempfiles import done, temp_path_for

SCRIPT = Path(__file__).with_name("blender_script.py")
TIMEOUT_S = 300


def find_blender(blender: str | None = None) -> str:
    """The Blender executable: ``blender`` if given (a path or a name on PATH), else ``blender`` on PATH."""
    found = shutil.which(blender or "blender")
    if found is None:
        raise InputError(
            f"no Blender found ({blender or 'blender'} is not on PATH): install it (Debian: apt-get install blender) "
            "or name it with --blender PATH"
        )
    return found


def write_blend(glb_path: str | os.PathLike, path: str | os.PathLike, *, blender: str | None = None) -> None:
    """Save the proxy at ``glb_path`` as a .blend at ``path`` (under a temporary name, renamed when saved)."""
    executable = find_blender(blender)
    path = os.fspath(path)
    tmp = temp_path_for(path)
    command = [executable, "-b", "--factory-startup", "--python-exit-code", "3", "--python", str(SCRIPT)]
    command += ["--", os.path.abspath(os.fspath(glb_path)), tmp]
    try:
        result = subprocess.run(command, capture_output=True, text=True, timeout=TIMEOUT_S)
        if result.returncode != 0 or not os.path.exists(tmp):
            tail = (result.stderr.strip() or result.stdout.strip()).splitlines()[-3:]
            raise RenderError(
                f"Blender could not save the proxy (exit {result.returncode}): {' | '.join(tail)}", path=path
            )
        os.replace(tmp, path)
    except subprocess.TimeoutExpired:
        raise RenderError(f"Blender did not finish within {TIMEOUT_S} s", path=path) from None
    except OSError as exc:
        raise RenderError(f"writing failed ({exc.strerror or exc})", path=path) from None
    finally:
        done(tmp)
