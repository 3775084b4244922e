"""Proxy geometry from a painting's layers (the paper's step 1, after Ink-and-Ray's bas-reliefs).

    from bary_comp.proxy import ProxyOptions, build_proxy, write_glb
    proxy = build_proxy("layers.psd", ProxyOptions(tilt_deg=12))
    write_glb(proxy, "proxy.glb")

``build_proxy`` reads the masks (``masks``, ``psd``), orders them (``depth``), inflates each
region (``relief``), triangulates its outline (``outline``) and carries every vertex along its
camera ray (``camera``) to its depth, so each object's silhouette seen from the camera is its
mask. The writers (``gltf``, ``usd``, ``blend``, ``preview``) turn the data into files.
"""

from bary_comp.proxy.build import build_proxy, read_masks
from bary_comp.proxy.camera import Camera
from bary_comp.proxy.gltf import write_glb
from bary_comp.proxy.model import Proxy, ProxyObject, ProxyOptions

__all__ = ["Camera", "Proxy", "ProxyObject", "ProxyOptions", "build_proxy", "read_masks", "write_glb"]
