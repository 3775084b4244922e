"""The ``bary-comp`` command line: the render command (``app``), the tools beside it (``tools``) and
the options they share (``options``)."""

from bary_comp.cli.app import main, render_app
from bary_comp.cli.tools import tools_app

__all__ = ["main", "render_app", "tools_app"]
