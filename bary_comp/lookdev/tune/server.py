"""The tuner's HTTP server: the page, rendered frames and a small JSON API, nothing else.

Routes (exact paths; anything else is 404, so no path can reach a file outside the allow-list):

- ``GET /``, ``/index.html``, ``/static/tune.js``, ``/static/tune.css``: the page, read once
  from the package at start-up;
- ``GET /render?frame=N&chain=TEXT&view=composite|w|w_filtered|t0|t1&width=PX&full=0|1&proxy=0|1&format=png|jpeg``:
  the image, ``width`` pixels wide (default: the preview width; ``full=1``: full resolution;
  ``proxy=1``: rendered on downscaled inputs where the chain allows, see ``proxy.py``);
  ``X-Bary-Chain`` holds the canonical chain text, ``X-Bary-Proxy`` 1 for a proxy. Several
  lights: ``chains=["TEXT", ...]`` (JSON, one per weight) instead of ``chain``; a ramp:
  ``knots=0,0.5,1``; ``X-Bary-Look`` holds them all; ``light=NAME`` picks the light the views
  ``t1``, ``w`` and ``w_filtered`` show (default: the first);
- ``GET /api/state``, ``GET /api/filters``, ``GET /api/parse?chain=TEXT``;
- ``GET /api/command`` with the look of ``/render`` (``chain``, ``chains``, ``knots``): the
  render command line of that look;
- ``POST /api/save`` with JSON ``{"chain": TEXT}``: writes the chain file; with
  ``{"target": "recipe", "chain": TEXT}`` or ``{"target": "recipe", "chains": [TEXT, ...],
  "knots": "0,0.5,1"}``: writes the whole look as a recipe. The only two files ever written,
  both named when the tuner started.

Bad requests are 400 with ``{"error": message}``. The server binds to loopback by default and
checks the Host header against the addresses it listens on (a web page elsewhere cannot reach
it through DNS rebinding); POST needs a JSON body, which a cross-site form cannot send.
"""

from __future__ import annotations

import json
import os
import signal
import sys
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from importlib import resources
from urllib.parse import parse_qs, urlsplit

from bary_comp import filters
from bary_comp.errors import BaryCompError
from bary_comp.lookdev.tune.session import FORMATS, RequestError, TuneSession

#: URL path -> (file in static/, content type). The only files the server ever sends.
ASSETS = {
    "/": ("index.html", "text/html; charset=utf-8"),
    "/index.html": ("index.html", "text/html; charset=utf-8"),
    "/static/tune.js": ("tune.js", "text/javascript; charset=utf-8"),
    "/static/tune.css": ("tune.css", "text/css; charset=utf-8"),
}
_MAX_BODY = 64 * 1024
_LOOPBACK = ("127.0.0.1", "localhost", "::1")


def load_assets() -> dict[str, tuple[bytes, str]]:
    folder = resources.files(__package__) / "static"
    files = {name: (folder / name).read_bytes() for name, _ in set(ASSETS.values())}
    return {path: (files[name], ctype) for path, (name, ctype) in ASSETS.items()}


class TuneServer(ThreadingHTTPServer):
    """A threading server that knows its session and stays quiet about dropped connections."""

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address, session: TuneSession, quiet: bool = True):
        self.session = session
        self.assets = load_assets()
        self.quiet = quiet
        super().__init__(address, TuneHandler)
        host, port = self.server_address[:2]
        assert isinstance(host, str), "an IP address (AF_INET or AF_INET6)"
        names = {host, *(_LOOPBACK if host in _LOOPBACK or host.startswith("127.") else ())}
        self.allowed_hosts = {f"{n}:{port}" for n in names} | {f"[{n}]:{port}" for n in names if ":" in n}

    def handle_error(self, request, client_address) -> None:
        exc = sys.exc_info()[1]
        if isinstance(exc, (ConnectionError, TimeoutError)):
            return
        print(f"bary-comp: tune: request failed: {type(exc).__name__}: {exc}", file=sys.stderr)


class TuneHandler(BaseHTTPRequestHandler):
    server_version = "bary-comp-tune"
    server: TuneServer

    def log_message(self, format: str, *args) -> None:  # noqa: A002 - the stdlib's name
        if not self.server.quiet:
            super().log_message(format, *args)

    # -- responses ----------------------------------------------------------------------------

    def _send(self, status: int, body: bytes, ctype: str, headers: dict | None = None) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        for k, v in (headers or {}).items():
            self.send_header(k, v)
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, data, status: int = 200) -> None:
        self._send(status, json.dumps(data).encode(), "application/json")

    def _error(self, status: int, message: str) -> None:
        self._json({"error": message}, status)

    def _not_found(self) -> None:
        self._send(404, b"not found\n", "text/plain; charset=utf-8")

    # -- routing ------------------------------------------------------------------------------

    def _host_ok(self) -> bool:
        host = self.headers.get("Host")
        return host is not None and host.lower() in self.server.allowed_hosts

    def _dispatch(self, method: str) -> None:
        try:
            if not self._host_ok():
                self._send(403, b"forbidden host\n", "text/plain; charset=utf-8")
                return
            parts = urlsplit(self.path)
            query = parse_qs(parts.query, keep_blank_values=True)
            path = parts.path
            if method in ("GET", "HEAD"):
                if path in self.server.assets:
                    body, ctype = self.server.assets[path]
                    self._send(200, body, ctype)
                elif path == "/render":
                    self._render(query)
                elif path == "/api/state":
                    self._json(self.server.session.state())
                elif path == "/api/filters":
                    self._json(filters.describe_all())
                elif path == "/api/parse":
                    self._json(self.server.session.parsed(_one(query, "chain") or ""))
                elif path == "/api/command":
                    look = self.server.session.parse_look(
                        _one(query, "chain"), _one(query, "chains"), _one(query, "knots")
                    )
                    self._json({"command": self.server.session.command(look), "look": str(look)})
                else:
                    self._not_found()
            elif method == "POST" and path == "/api/save":
                self._save()
            else:
                self._not_found()
        except RequestError as exc:
            self._error(400, str(exc))
        except BaryCompError as exc:
            self._error(500, str(exc))
        except (ConnectionError, TimeoutError):
            pass
        except Exception as exc:  # noqa: BLE001 - one line to the page, never a traceback
            self._error(500, f"internal error: {type(exc).__name__}: {exc}")

    def do_GET(self) -> None:  # noqa: N802 - the stdlib's name
        self._dispatch("GET")

    def do_HEAD(self) -> None:  # noqa: N802
        self._dispatch("HEAD")

    def do_POST(self) -> None:  # noqa: N802
        self._dispatch("POST")

    # -- endpoints ----------------------------------------------------------------------------

    def _render(self, query) -> None:
        session = self.server.session
        frame = session.frame_number(_one(query, "frame"))
        chain = session.parse_look(_one(query, "chain"), _one(query, "chains"), _one(query, "knots"))
        view = _one(query, "view") or "composite"
        full = _flag(_one(query, "full"))
        proxy = _flag(_one(query, "proxy"))
        fmt = (_one(query, "format") or "png").lower().replace("jpg", "jpeg")
        width = _width(_one(query, "width"))
        body, is_proxy = session.render(frame, chain, view, full, fmt, width, proxy, _one(query, "light"))
        self._send(
            200,
            body,
            FORMATS[fmt],
            {
                "X-Bary-Chain": str(chain.chain),
                "X-Bary-Look": str(chain),
                "X-Bary-Frame": str(frame),
                "X-Bary-Proxy": "1" if is_proxy else "0",
            },
        )

    def _save(self) -> None:
        ctype = (self.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            raise RequestError("POST a JSON body (Content-Type: application/json)")
        try:
            length = int(self.headers.get("Content-Length") or "0")
        except ValueError:
            raise RequestError("bad Content-Length") from None
        if not 0 < length <= _MAX_BODY:
            raise RequestError(f"the body must be 1 to {_MAX_BODY} bytes")
        try:
            data = json.loads(self.rfile.read(length))
        except (ValueError, UnicodeDecodeError):
            raise RequestError("the body is not JSON") from None
        if isinstance(data, dict) and data.get("target") == "recipe":
            self._json(self.server.session.save_recipe(_look_of_body(self.server.session, data)))
            return
        if not isinstance(data, dict) or not isinstance(data.get("chain"), str):
            raise RequestError('the body must be {"chain": "<filtergraph>"}')
        self._json(self.server.session.save(data["chain"]))


def _look_of_body(session: TuneSession, data: dict):
    """The look a recipe Save names: as ``/render``'s query, ``chains`` a JSON list here."""
    chain, chains, knots = data.get("chain"), data.get("chains"), data.get("knots")
    if not all(v is None or isinstance(v, str) for v in (chain, knots)) or not (
        chains is None or isinstance(chains, list)
    ):
        raise RequestError(
            'the body must be {"target": "recipe", "chains": ["<filtergraph>", ...], "knots": "0,0.5,1"}'
        )
    return session.parse_look(chain, None if chains is None else json.dumps(chains), knots)


def _flag(text: str | None) -> bool:
    return (text or "0") not in ("0", "", "false", "no")


def _width(text: str | None) -> int | None:
    if not text:
        return None
    try:
        width = int(text)
    except ValueError:
        raise RequestError(f"width must be a whole number of pixels, got {text!r}") from None
    if width < 1:
        raise RequestError(f"width must be at least 1 pixel, got {width}")
    return width


def _one(query: dict, name: str) -> str | None:
    values = query.get(name)
    if not values:
        return None
    if len(values) > 1:
        raise RequestError(f"give {name} once")
    return values[0]


def make_server(session: TuneSession, host: str = "127.0.0.1", port: int = 0, quiet: bool = True) -> TuneServer:
    """A server bound to ``host:port`` (port 0: a free one); not yet serving."""
    try:
        return TuneServer((host, port), session, quiet=quiet)
    except OSError as exc:
        raise BaryCompError(f"tune: cannot listen on {host}:{port} ({exc.strerror or exc})") from None


def url_of(server: TuneServer) -> str:
    host, port = server.server_address[:2]
    assert isinstance(host, str), "an IP address (AF_INET or AF_INET6)"
    shown = f"[{host}]" if ":" in host else host
    return f"http://{shown}:{port}/"


def _can_open_browser() -> bool:
    # Without a display, webbrowser falls back to text browsers that would take over the terminal.
    if sys.platform in ("darwin", "win32"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def serve(session: TuneSession, host: str = "127.0.0.1", port: int = 0, open_browser: bool = True) -> int:
    """Serve until Ctrl-C (or SIGTERM); print the URL on a line of its own first."""
    server = make_server(session, host, port)
    url = url_of(server)
    print(url, flush=True)
    if host not in _LOOPBACK and not host.startswith("127."):
        print(f"bary-comp: warning: the tuner listens on {host}: anyone who can reach it can use it", file=sys.stderr)
    print(
        f"bary-comp: tuning {session.frames_text()}; Save writes {session.save_path}; Ctrl-C stops",
        file=sys.stderr,
        flush=True,
    )
    if open_browser and _can_open_browser():
        import webbrowser

        threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()

    def stop(signum, frame):
        raise KeyboardInterrupt

    # Both signals get a handler of their own: Python installs its Ctrl-C handler only when
    # SIGINT was not ignored at start-up, and a process started from a background job, as CI
    # runners and batch shells do, inherits SIGINT ignored.
    previous = {}
    if threading.current_thread() is threading.main_thread():
        previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        server.serve_forever(poll_interval=0.2)
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    print("bary-comp: tuner stopped", file=sys.stderr, flush=True)
    return 0
