"""``bary-comp scene MASKS ...``: a painting's masks (a folder, a layered PSD, or a label image
with its TOML) become a proxy (``bary_comp.proxy``), written as glTF binary, which the scene stage
then renders as it renders any ``.glb``.

The proxy goes into the passes folder (``DIR/<masks' name>.glb``) or, without ``--passes``, into
the cache (``proxies/``); a file whose bytes would not change is not rewritten, so the scene's
description and its frames stay cached. ``--object`` keys go to both: the proxy's (shape,
relief_px, round, motion ...) shape the meshes, the scene's (reflection, ior ...) go into the
glTF extras and, from the command line, into the scene stage.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping
from pathlib import Path

from bary_comp.io.tempfiles import write_atomic
from bary_comp.objects import ObjectSettings
from bary_comp.proxy import ProxyOptions, build_proxy
from bary_comp.proxy.gltf import glb_bytes
from bary_comp.proxy.masks import is_psd
from bary_comp.recipe.scene_model import SceneOptions
from bary_comp.scene.cache import Cache, digest_of


def is_masks(path: str, labels: str | None) -> bool:
    """Whether SCENE names masks rather than a scene file: a folder, a PSD, or (with --labels) a label image."""
    return os.path.isdir(path) or (os.path.isfile(path) and is_psd(path)) or (labels is not None and path != "")


def proxy_scene(
    options: SceneOptions, proxy_options: ProxyOptions, objects: Mapping[str, ObjectSettings]
) -> SceneOptions:
    """``options`` with its scene the proxy built from its masks (written if changed)."""
    masks = options.scene
    proxy_options = dataclasses.replace(proxy_options, objects=dict(objects))
    proxy = build_proxy(masks, proxy_options)
    data = glb_bytes(proxy)
    stem = Path(masks.rstrip("/")).stem or "proxy"
    if options.passes is not None:
        folder = Path(options.passes)
    else:
        identity = {"masks": os.path.abspath(masks), "options": repr(proxy_options)}
        folder = Cache(options.cache).root / "proxies" / f"{stem}-{digest_of(identity)[:12]}"
    path = folder / f"{stem}.glb"
    folder.mkdir(parents=True, exist_ok=True)
    if not (path.is_file() and path.read_bytes() == data):
        write_atomic(str(path), data)
    return dataclasses.replace(options, scene=str(path.resolve()))
