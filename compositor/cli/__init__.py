"""The ``bary-comp`` command line: the render command and the tools beside it."""

from compositor.cli.app import main

__all__ = ["main"]
