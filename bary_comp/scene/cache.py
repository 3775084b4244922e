"""The scene stage's cache: every pass's frames, each keyed by what its pixels depend on.

A frame's key is a digest of: the protocol and Blender's version; the scene's digest of that
frame (``geometry``: the meshes, their motion, the cameras, the render settings; for W also
``lighting``: the lights and the world); for a sticky projection the geometry at the frame it
projects from; the pass's own settings (:func:`bary_comp.scene.request.pass_settings`: samples,
seed, filter, resolution, camera, the objects' k_s, t, eta and, for W, colour; a T pass's
painting by its bytes; a W pass's lights). So a look change (W filters, the composite's
settings) keys nothing new and renders nothing; a light change keys only the W passes anew;
frames whose digests agree (a still camera over still proxies) share one render.

Layout of the folder (the user cache folder's ``bary-comp/scene-cache``, or ``--cache DIR``):
``frames/ab/<key>.exr`` the frames, ``describe/<key>.json`` scene descriptions, ``shots/`` the
passes folders of runs without ``--passes``, ``logs/`` Blender's output of failed runs, and
``staging/HOST/.bctmp-PID-N/`` the folders Blender renders into before each frame is moved into
place (per machine, so a farm's nodes can share the cache).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import socket
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from bary_comp.errors import BlenderFailed, RenderError
from bary_comp.io.tempfiles import done, remove_stale, temp_path_for, write_atomic
from bary_comp.scene.request import PROTOCOL, SceneJob, pass_settings, projection_frame
from bary_comp.scene.setup import cache_home
from bary_comp.settings import LightRig

FrameKey = tuple[str, int]  # (pass name, frame)


def default_root() -> Path:
    return cache_home() / "bary-comp" / "scene-cache"


def digest_of(data: Any) -> str:
    """The sha256 of ``data`` as canonical JSON (sorted keys, no spaces)."""
    text = json.dumps(data, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def _digest_at(table: Mapping[int, str], frame: int, what: str, scene: str) -> str:
    try:
        return table[frame]
    except KeyError:
        raise BlenderFailed(
            f"the scene script's description of {scene} has no {what} digest of frame {frame}"
        ) from None


def frame_keys(job: SceneJob) -> dict[FrameKey, str]:
    """The key of every pass's every frame of ``job``."""
    d = job.description
    sticky = projection_frame(job)
    # what the scene's digests do not see moves with the frame: the rig's sun (W), ripples (all)
    rippling = any(str(o.properties.get("bary_motion", "")).lower() == "ripple" for o in d.objects)
    keys: dict[FrameKey, str] = {}
    for spec in job.passes:
        settings = pass_settings(job, spec)
        per_frame = rippling or (spec.kind == "weight" and job.light_rig != LightRig.none)
        for frame in job.frames:
            parts: dict[str, Any] = {
                "protocol": PROTOCOL,
                "blender": d.blender,
                "settings": settings,
                "geometry": _digest_at(d.geometry, frame, "geometry", job.options.scene),
            }
            if spec.kind == "weight":
                parts["lighting"] = _digest_at(d.lighting, frame, "lighting", job.options.scene)
            elif sticky is not None:
                parts["projected_from"] = _digest_at(d.geometry, sticky, "geometry", job.options.scene)
            if job.options.animated_seed or per_frame:
                parts["frame"] = frame  # no two frames alike
            keys[(spec.name, frame)] = digest_of(parts)
    return keys


def place_file(source: Path, dest: Path) -> None:
    """Put ``source`` at ``dest`` by a hard link (a copy across file systems), under a temporary
    name renamed into place: ``dest`` is never seen half-written."""
    dest.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path_for(str(dest))
    try:
        try:
            os.link(source, tmp)
        except OSError:
            shutil.copyfile(source, tmp)
        os.replace(tmp, dest)
    except OSError as exc:
        raise RenderError(f"cannot place the frame ({exc.strerror or exc})", path=dest) from None
    finally:
        done(tmp)


class Cache:
    """The cache folder."""

    def __init__(self, root: str | os.PathLike | None = None):
        self.root = Path(root) if root is not None else default_root()
        try:
            self.root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RenderError(f"cannot make the scene cache folder ({exc.strerror or exc})", path=self.root) from None
        # Blender renders into folders of this machine's own (a shared cache serves a farm): only
        # those of this machine's dead processes are removed, never another machine's in use.
        self.stage_root = self.root / "staging" / (socket.gethostname() or "localhost")
        try:
            self.stage_root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RenderError(f"cannot make the scene cache folder ({exc.strerror or exc})", path=self.root) from None
        remove_stale(str(self.stage_root))  # what a killed run left

    @property
    def logs(self) -> Path:
        return self.root / "logs"

    def frame(self, key: str) -> Path:
        return self.root / "frames" / key[:2] / f"{key}.exr"

    def has(self, key: str) -> bool:
        return self.frame(key).is_file()

    def adopt(self, source: Path, key: str) -> Path:
        """Move a finished frame Blender wrote (inside this folder) to its key."""
        path = self.frame(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            os.replace(source, path)
        except OSError as exc:
            raise RenderError(f"cannot keep the frame in the cache ({exc.strerror or exc})", path=source) from None
        return path

    def staging(self) -> Path:
        """A new folder for Blender to render into, removed by :func:`release` (or by the next
        run, if this one is killed)."""
        folder = Path(temp_path_for(str(self.stage_root / "render")))
        folder.mkdir()
        return folder

    @staticmethod
    def release(folder: Path) -> None:
        done(str(folder))

    def shot_folder(self, name: str, identity: Any) -> Path:
        """The passes folder of a run without ``--passes``: one per scene and settings."""
        stem = "".join(c if c.isalnum() or c in "._-" else "_" for c in name)[:40]
        return self.root / "shots" / f"{stem}-{digest_of(identity)[:12]}"

    def load_description(self, key: str) -> dict[str, Any] | None:
        with contextlib.suppress(OSError, ValueError):
            data = json.loads((self.root / "describe" / f"{key}.json").read_text(encoding="utf-8"))
            return data if isinstance(data, dict) else None
        return None

    def save_description(self, key: str, data: dict[str, Any]) -> None:
        path = self.root / "describe" / f"{key}.json"
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(str(path), json.dumps(data).encode("utf-8"))
