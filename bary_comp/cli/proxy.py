"""``bary-comp proxy MASKS -o proxy.glb``: registered bas-relief proxies from a painting's layers.

Heavy modules (numpy, scipy, trimesh, psd-tools, usd-core) load inside the command, so that
``bary-comp --help`` does not pay for them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import typer

from bary_comp.cli.options import OBJECT, PROXY_SHAPE, REQUIRED, Namespace, Param, command, fail, opt

EPILOG = """\
MASKS is a folder of mask images (one object per file, named by its stem, inside where the mask
is above 0.5), a layered PSD (one object per visible layer, the top layer nearest), or a label
image with --labels naming its colours. Every object becomes a relief whose silhouette seen from
the camera written into the file is its mask.

\b
Examples:
  bary-comp proxy layers.psd -o proxy.glb --object water:shape=ground:reflection=0.6
  bary-comp proxy masks/ -o proxy.glb --order boat,tree,hill,water --object water:shape=ground
  bary-comp proxy labels.png --labels labels.toml -o proxy.glb --preview relief.png --blend proxy.blend

See docs/proxy.md for the shapes, the camera, the depth order and what goes into the file.
"""

PROXY: tuple[Param, ...] = (
    Param(
        "masks",
        str,
        REQUIRED,
        "A folder of mask images, a layered PSD, or a label image (with --labels).",
        argument=True,
        typer_kw={"metavar": "MASKS", "show_default": False},
    ),
    opt("output", Path, REQUIRED, "The proxy to write, glTF binary (.glb).", "-o", "--output", show_default=False),
    *PROXY_SHAPE,
    OBJECT,
    opt("fps", float, 24.0, "Frame rate that period_frames counts in (for the glTF animations of motion=).", min=0.001),
    opt("preview", Path | None, None, "Also write the relief, shaded by its normals, as a PNG."),
    opt("usd", Path | None, None, "Also write the proxy as USD (.usd, .usda, .usdc; needs usd-core)."),
    opt("blend", Path | None, None, "Also write the proxy as a .blend (through Blender)."),
    opt("blender", str | None, None, "The Blender executable for --blend (default: blender on PATH)."),
    opt("overwrite", bool, False, "Replace existing outputs."),
    opt("quiet", bool, False, "No summary and no notes.", "-q", "--quiet"),
)

_EXTENSIONS = {"output": (".glb",), "preview": (".png",), "usd": (".usd", ".usda", ".usdc"), "blend": (".blend",)}


def _outputs(args: Namespace) -> list[str]:
    paths = []
    for name, extensions in _EXTENSIONS.items():
        value = getattr(args, name)
        if value is None:
            continue
        if value.suffix.lower() not in extensions:
            flag = "-o" if name == "output" else f"--{name}"
            fail(f"{flag} {value}: the file name must end in {' or '.join(extensions)}", 2)
        paths.append(str(value))
    if len(set(paths)) != len(paths):
        fail("two outputs name the same file", 2)
    return paths


def proxy_options(args: Namespace, **settings: Any):
    """The proxy's settings from the options ``bary-comp proxy`` and ``bary-comp scene MASKS``
    share; ``settings`` (the objects, a default frame rate) go over them."""
    from bary_comp.proxy import ProxyOptions

    fields: dict[str, Any] = {
        "order": tuple(n.strip() for n in args.order.split(",")) if args.order else None,
        "ignore": tuple(args.ignore or ()),
        "labels": None if args.labels is None else str(args.labels),
        "fov_deg": args.fov_deg,
        "tilt_deg": args.camera_tilt_deg,
        "orthographic": args.orthographic,
        "cell_px": args.cell_px,
        "completion": args.completion,
        "fps": args.fps,
    }
    return ProxyOptions(**{**fields, **settings})


@command(PROXY)
def proxy_command(args: Namespace) -> None:
    """Build bas-relief proxy geometry registered to a painting from its layers (masks)."""
    import os

    from bary_comp.errors import BaryCompError
    from bary_comp.io.output_safety import check_outputs
    from bary_comp.objects import parse_object_options
    from bary_comp.proxy import build_proxy, write_glb

    outputs = _outputs(args)
    try:
        inputs = [args.masks] + ([str(args.labels)] if args.labels is not None else [])
        folders = [args.masks] if os.path.isdir(args.masks) else []
        check_outputs(
            outputs,
            [p for p in inputs if os.path.isfile(p)],
            folders,
            replace=args.overwrite,
            example="proxy.glb",
        )
        options = proxy_options(args, objects=parse_object_options(args.object or []))
        proxy = build_proxy(args.masks, options)
        write_glb(proxy, args.output)
        if args.usd is not None:
            from bary_comp.proxy.usd import write_usd

            write_usd(proxy, args.usd)
        if args.preview is not None:
            from bary_comp.proxy.preview import write_preview

            write_preview(proxy, args.preview)
        if args.blend is not None:
            from bary_comp.proxy.blend import write_blend

            write_blend(args.output, args.blend, blender=args.blender)
    except BaryCompError as exc:
        fail(str(exc), exc.exit_code)
    if not args.quiet:
        for note in proxy.notes:
            typer.echo(f"bary-comp: note: {note}", err=True)
        camera = proxy.camera
        typer.echo(
            f"bary-comp: wrote {args.output}: {len(proxy.objects)} objects, {proxy.triangles} triangles, "
            f"camera {camera.width_px}x{camera.height_px} "
            + ("orthographic" if camera.orthographic else f"fov {camera.fov_deg:g} deg")
            + f", tilt {camera.tilt_deg:g} deg",
            err=True,
        )
