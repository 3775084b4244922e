"""Rendering through one of bary-comp's two paths on purpose, and making sure it was that one.

``bands``: frames stream through in bands of rows (16 rows here, so that small test images span
many bands and tile rows); ``whole``: ``BARY_COMP_WHOLE_FRAMES`` is set, so whole frames go
through, as a whole-frame W filter would make them.
"""

from __future__ import annotations

PATHS = ("bands", "whole")
BAND_ROWS = 16


def _forbidden(what):
    def fail(*args, **kwargs):
        raise AssertionError(f"{what} on this path")

    return fail


def render_by(path: str, monkeypatch, t0, t1, w, out, **options):
    from bary_comp import render
    from bary_comp.pipeline import banded
    from bary_comp.pipeline import load as loader

    monkeypatch.setattr(banded, "BAND_ROWS", BAND_ROWS)
    if path == "bands":
        monkeypatch.setattr(loader, "read_pixels", _forbidden("a whole-frame read"))
    else:
        monkeypatch.setattr(loader, "RowReader", _forbidden("a band read"))
        monkeypatch.setenv(banded.WHOLE_FRAMES_ENV, "1")
    options.setdefault("exr_type", "float")
    return render(str(t0), str(t1), str(w), str(out), overwrite=True, **options)
