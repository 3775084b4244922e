"""``bary-comp tune``: art-direct the W chain live in a web page.

:class:`TuneSession` holds one plan of the three inputs and renders any frame through any chain
with the render's own code (:meth:`bary_comp.pipeline.runner.FrameStages.stages`); :func:`serve`
puts it behind a small loopback HTTP server (stdlib ``ThreadingHTTPServer``) that serves a fixed
set of page assets from ``static/``, rendered frames and a JSON API. Nothing else on disk is
ever served.
"""

from bary_comp.lookdev.tune.server import make_server, serve
from bary_comp.lookdev.tune.session import TuneSession

__all__ = ["TuneSession", "make_server", "serve"]
