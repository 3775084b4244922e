"""bary-comp: barycentric compositing of T0/T1/W render sequences, C = T1*W + T0*(1-W).

Python API::

    from bary_comp import Light, composite, render
    c = composite(t0, t1, w)                      # float32 H x W x C arrays
    render("T0/", "T1/", "W/", "out.mp4", chain="hue=30")
    render(output="out.mp4", base="T0/", lights=[Light("key", "T1_key/", "W_key/"), Light("rim", "T1_rim/", "W_rim/")])
    render(output="out.mp4", ramp=["T0/", "Tmid/", "T1/"], w="W/", knots=(0, 0.4, 1))

Heavy modules load on first use, so that importing this package (and ``bary-comp --help``) is
fast.
"""

from bary_comp.version import __version__

__all__ = ["composite", "render", "make_plan", "Light", "RenderOptions", "BaryCompError", "__version__"]


def __getattr__(name):
    if name == "composite":
        from bary_comp.pipeline.blend import composite

        return composite
    if name == "render":
        from bary_comp.pipeline.entry import render

        return render
    if name == "make_plan":
        from bary_comp.pipeline.plan import make_plan

        return make_plan
    if name == "Light":
        from bary_comp.pipeline.inputs import Light

        return Light
    if name == "RenderOptions":
        from bary_comp.pipeline.options import RenderOptions

        return RenderOptions
    if name == "BaryCompError":
        from bary_comp.errors import BaryCompError

        return BaryCompError
    raise AttributeError(f"module 'bary_comp' has no attribute {name!r}")
