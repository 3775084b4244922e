"""The tuner's state: one plan of the inputs, rendered through whatever chain the page asks for.

Why a session object: moving a slider re-filters the same frame many times a second, and
playback asks for the frames ahead of the playhead while the artist compares two chains. So the
decoded inputs are kept (a small per-input cache, shared by every chain), one renderer is kept
per recent chain (a temporal filter's intermediate frames are shared by the frames that follow,
within a bounded window), a frame's stages are kept briefly (the views of one frame asked for
at once share them) and finished views are kept, each cache bounded in bytes, so memory does
not grow with the sequence; concurrent requests for the same value wait for one computation.

Exact views are computed at full resolution, as a render would (filters measure sizes in
pixels); only the finished stage is downscaled for the page, in the working space (area
averaging of light) and then converted to display, so a preview pixel is the mean of the light
of the rendered pixels it covers and a full-resolution view is the render's pixels. Proxies
(``proxy.py``) run the chain on downscaled inputs instead: the page shows one first.

With several lights or a ramp (:meth:`TuneSession.for_inputs`) the page asks for a look
(``look.py``: a chain per weight, a ramp's knots) where it asks for W's chain otherwise; the
views T1, W and W after the chain show the light the page picks (``light``: its name; the
first light by default), T0 the base. Whatever the inputs,
the page shows the command line of the whole look (``command.py``), and Save writes either the
chain file or the whole look as a recipe.
"""

from __future__ import annotations

import dataclasses
import json
import math
import shlex
import threading
from collections import OrderedDict
from pathlib import Path

import numpy as np

from bary_comp import filters
from bary_comp.errors import BaryCompError
from bary_comp.filters.params import params_of
from bary_comp.io.png import encode_png
from bary_comp.io.sequence import format_frames
from bary_comp.lookdev.preview import CachedLoader, display_uint8
from bary_comp.lookdev.tune.cache import ByteLRU
from bary_comp.lookdev.tune.command import SettingsArgs, look_recipe, render_command
from bary_comp.lookdev.tune.look import Look, plan_of
from bary_comp.lookdev.tune.proxy import ProxyLoader, proxy_chain
from bary_comp.pipeline.inputs import Inputs, three_inputs
from bary_comp.pipeline.load import input_loaders
from bary_comp.pipeline.output import frame_rate
from bary_comp.pipeline.plan import plan_for
from bary_comp.pipeline.runner import FrameStages
from bary_comp.recipe import save_recipe
from bary_comp.version import __version__

VIEWS = ("composite", "w", "w_filtered", "t0", "t1")
#: Views that do not depend on the chain (computed once per frame and width, from the input
#: they show).
PLAIN_VIEWS = frozenset({"t0", "t1", "w"})
#: Views of one light (its painting, its weight as read and as blended): with several lights,
#: of the light a request names.
LIGHT_VIEWS = frozenset({"t1", "w", "w_filtered"})
FORMATS = {"png": "image/png", "jpeg": "image/jpeg"}
#: The preview widths the page offers besides full resolution (and the --preview-width given).
PREVIEW_WIDTHS = (480, 960)
_VIEW_BUDGET = 256 * 2**20  # bytes of finished 8-bit views kept
#: Bytes of working-space stages kept (inputs, filtered W and composite: about 125 MB for a
#: 1080p RGB frame), so that the views of a frame asked for at once share one computation.
_STAGE_BUDGET = 320 * 2**20
_RENDERERS = 8  # renderers (and temporal memos) kept: exact and proxy, of A, B and the previous pair
_PROXY_SIZES = 2  # preview widths whose downscaled inputs are kept
_PROXY_LOADER_BUDGET = 64 * 2**20  # bytes of downscaled frames kept per input and width
#: Frames either side of the latest one whose temporal intermediates a renderer keeps: the
#: page renders a few frames ahead of the playhead, out of order.
_MEMO_WINDOW = 16


def _stage_bytes(stages: dict) -> int:
    """Bytes the stages keep alive (inputs shared with the loaders' caches counted too: an
    entry may outlive them there)."""
    return sum(stages[k].nbytes for k in ("t0", "t1", "w", "result", "w_filtered") if stages.get(k) is not None)


def _no_settings(options) -> tuple[str, ...]:
    """A command line without settings: for sessions made outside the CLI with default settings."""
    return ()


class RequestError(Exception):
    """A bad request from the page (HTTP 400): the message is shown to the user."""


def chain_json(chain) -> list[dict]:
    """A chain as the page edits it: every filter with all of its option values."""
    out = []
    for f in chain:
        values = {}
        for p in params_of(type(f)):
            v = getattr(f, p.name)
            values[p.name] = list(v) if isinstance(v, tuple) else v
        out.append({"name": f.name, "values": values})
    return out


class TuneSession:
    """Renders frames of one plan through chains given as filtergraph text."""

    def __init__(
        self,
        t0: str,
        t1: str,
        w: str,
        options,
        *,
        save_path: str | Path = "look.toml",
        recipe_path: str | Path | None = None,
        preview_width: int = 640,
        settings_args: SettingsArgs = _no_settings,
        view_budget: int = _VIEW_BUDGET,
    ):
        self._setup(
            three_inputs(t0, t1, w, options),
            options,
            save_path=save_path,
            recipe_path=recipe_path,
            preview_width=preview_width,
            settings_args=settings_args,
            view_budget=view_budget,
        )

    @classmethod
    def for_inputs(
        cls,
        inputs: Inputs,
        options,
        *,
        save_path: str | Path = "look.toml",
        recipe_path: str | Path | None = None,
        preview_width: int = 640,
        settings_args: SettingsArgs = _no_settings,
        view_budget: int = _VIEW_BUDGET,
    ) -> TuneSession:
        """A session of any inputs: several lights (a chain per weight) or a ramp (its knots
        tunable too). Save writes the chain file ``save_path`` or the recipe ``recipe_path``
        (default: beside the chain file, ``<name>.recipe.toml``). ``settings_args`` prints the
        settings in the command line shown (bary-comp tune passes the CLI's; default: none)."""
        session = cls.__new__(cls)
        session._setup(
            inputs,
            options,
            save_path=save_path,
            recipe_path=recipe_path,
            preview_width=preview_width,
            settings_args=settings_args,
            view_budget=view_budget,
        )
        return session

    def _setup(
        self, inputs: Inputs, options, *, save_path, recipe_path, preview_width, settings_args, view_budget
    ) -> None:
        #: What the printed command and the saved recipe name: the inputs and settings as given.
        self.inputs, self.options, self.settings_args = inputs, options, settings_args
        # Every frame of the sequence: the page may scrub anywhere and add a temporal filter,
        # so W's frame map must cover the whole timeline.
        self.plan = plan_for(inputs, dataclasses.replace(options, frames=None))
        self.initial_chain = self.plan.chain
        specs = self.plan.specs
        self.initial_look = Look(self.plan.weight_chains, specs.ramp.knots if specs.ramp else None)
        #: The labels of the inputs the views t0, t1 and w show: the base, the first painting
        #: and the first weight (T0, T1 and W with one light); :meth:`light_labels` those of
        #: another light.
        self.plain_labels = {"t0": specs.base.label, "t1": specs.paintings[0].label, "w": specs.weights[0].label}
        #: Lights (not a ramp's weight): each light's name and its index among the weights.
        self.lights = (
            {spec.light: k for k, spec in enumerate(specs.weights) if spec.light} if specs.ramp is None else {}
        )
        # The page shows colour only, and a composite's colour does not depend on alpha (each
        # channel is blended alone): inputs are read without alpha and blended in three channels.
        loaders = input_loaders(self.plan.inputs, self.plan.width, self.plan.height, alpha=False)
        self.loaders = {label: CachedLoader(loader) for label, loader in loaders.items()}
        self.save_path = Path(save_path)
        self.recipe_path = (
            Path(recipe_path)
            if recipe_path is not None
            else self.save_path.with_name(self.save_path.stem + ".recipe.toml")
        )
        self.preview_width = int(preview_width)
        self._views = ByteLRU(view_budget, lambda image: image.nbytes)
        self._stages = ByteLRU(_STAGE_BUDGET, _stage_bytes)
        self._renderers: OrderedDict = OrderedDict()
        self._proxy_loaders: OrderedDict = OrderedDict()
        self._renderers_lock = threading.Lock()
        self._save_lock = threading.Lock()

    # -- chains -------------------------------------------------------------------------------

    def parse_chain(self, text: str | None):
        """``text`` as a chain (None: the chain the tuner started with); RequestError if bad."""
        if text is None:
            return self.initial_chain
        try:
            return filters.parse(text)
        except filters.FilterError as exc:
            raise RequestError(str(exc)) from None

    def parse_look(self, chain: str | None, chains: str | None = None, knots: str | None = None) -> Look:
        """The look a request names: ``chain`` for the first weight (W), or ``chains`` a JSON
        list of one filtergraph per weight; ``knots`` a ramp's knots, comma-separated. What is
        not given is the look the tuner started with; RequestError if bad."""
        weights = self.plan.specs.weights
        if chains is None:
            picked = (self.parse_chain(chain), *self.initial_look.chains[1:])
        else:
            try:
                texts = json.loads(chains)
            except ValueError:
                raise RequestError("chains must be a JSON list of filtergraphs") from None
            if not isinstance(texts, list) or len(texts) != len(weights) or not all(isinstance(t, str) for t in texts):
                labels = ", ".join(spec.label for spec in weights)
                raise RequestError(f"chains must list {len(weights)} filtergraph(s), one per weight ({labels})")
            picked = tuple(self._labelled(spec.label, t) for spec, t in zip(weights, texts, strict=True))
        return Look(picked, self._knots(knots))

    def _labelled(self, label: str, text: str):
        try:
            return filters.parse(text)
        except filters.FilterError as exc:
            raise RequestError(f"{label}: {exc}") from None

    def _knots(self, text: str | None) -> tuple[float, ...] | None:
        ramp = self.plan.specs.ramp
        if text is None:
            return self.initial_look.knots
        if ramp is None:
            raise RequestError("knots: these inputs are not a ramp")
        try:
            knots = tuple(float(k) for k in text.split(","))
        except ValueError:
            raise RequestError(f"knots must be numbers separated by commas, got {text!r}") from None
        if len(knots) != len(ramp.knots) or not all(math.isfinite(k) for k in knots):
            raise RequestError(f"knots: give {len(ramp.knots)} finite numbers, one per painting, got {text!r}")
        if any(not b > a for a, b in zip(knots, knots[1:])):
            raise RequestError(f"knots must increase strictly, got {text!r}")
        return knots

    def look_of(self, chain) -> Look:
        """``chain`` (W's chain: the other weights keep theirs) or a look, as a look."""
        if isinstance(chain, Look):
            return chain
        return dataclasses.replace(self.initial_look, chains=(chain, *self.initial_look.chains[1:]))

    def command(self, chain, chain_file: str | None = None) -> str:
        """The render command line that renders this chain's (or look's) pictures (see
        :func:`~bary_comp.lookdev.tune.command.render_command`)."""
        return render_command(self.inputs, self.options, self.look_of(chain), self.settings_args, chain_file)

    def _chain_command(self, chain, chain_file: str | None = None) -> str:
        """The command of one chain alone: W's with one weight; "" with several lights, where a
        chain is one light's and the page asks for the whole look's (``/api/command``)."""
        return self.command(chain, chain_file) if len(self.inputs.weights) == 1 else ""

    def frame_number(self, text: str | None) -> int:
        if text is None:
            return self.plan.frames[0]
        try:
            frame = int(text)
        except ValueError:
            raise RequestError(f"frame must be an integer, got {text!r}") from None
        if frame not in set(self.plan.frames):
            raise RequestError(f"frame {frame} is not in the sequence ({self.frames_text()})")
        return frame

    def frames_text(self) -> str:
        return format_frames(self.plan.frames)

    # -- rendering ----------------------------------------------------------------------------

    def renderer(self, chain, width: int | None = None):
        """The renderer of ``chain`` or a look (at the proxy ``width``: on downscaled inputs),
        shared by the requests for its frames."""
        look = self.look_of(chain)
        key = (str(look), width)
        with self._renderers_lock:
            renderer = self._renderers.get(key)
            if renderer is None:
                loaders = self.loaders if width is None else self._proxy_loaders_of(width)
                # The loaders hold colour only (see __init__).
                renderer = FrameStages(plan_of(self.plan, look), loaders=loaders, has_alpha=False)
                self._renderers[key] = renderer
                while len(self._renderers) > _RENDERERS:
                    self._renderers.popitem(last=False)
            self._renderers.move_to_end(key)
        return renderer

    def _proxy_loaders_of(self, width: int) -> dict:
        loaders = self._proxy_loaders.get(width)
        if loaders is None:
            height = max(1, round(self.plan.height * width / self.plan.width))
            loaders = self._proxy_loaders[width] = {
                label: CachedLoader(ProxyLoader(loader, width, height), budget=_PROXY_LOADER_BUDGET)
                for label, loader in self.loaders.items()
            }
            while len(self._proxy_loaders) > _PROXY_SIZES:
                self._proxy_loaders.popitem(last=False)
        self._proxy_loaders.move_to_end(width)
        return loaders

    def proxy_chain(self, chain, width: int):
        """The chain a proxy ``width`` pixels wide runs, or None: no proxy at that width (full
        resolution, or a pixel size that cannot be scaled)."""
        if width >= self.plan.width:
            return None
        look = self.look_of(chain)
        chains = [proxy_chain(c, width / self.plan.width) for c in look.chains]
        return None if None in chains else dataclasses.replace(look, chains=tuple(chains))

    def width_of(self, width: int | None, full: bool = False) -> int:
        """The width a view is shown at: ``width`` (default: the preview width), never wider
        than the frame; ``full`` gives the frame's own width."""
        if full:
            return self.plan.width
        return max(1, min(self.plan.width, int(width or self.preview_width)))

    def _shown(self, renderer, array: np.ndarray, width: int) -> np.ndarray:
        if width < array.shape[1]:
            import cv2

            height = max(1, round(array.shape[0] * width / array.shape[1]))
            small = cv2.resize(
                np.ascontiguousarray(array, dtype=np.float32), (width, height), interpolation=cv2.INTER_AREA
            )
            array = small.reshape(height, width, array.shape[2])
        return display_uint8(renderer, array)

    def stages(self, frame: int, chain, width: int, proxy=None) -> tuple[object, dict]:
        """The renderer and the stages of ``frame`` through ``chain`` (through ``proxy`` at
        ``width`` when given), cached."""
        renderer = self.renderer(chain) if proxy is None else self.renderer(proxy, width)

        def compute():
            stages = renderer.stages(frame)
            for wstage in renderer.wstages:
                if wstage.radius:
                    wstage.release_outside(frame, _MEMO_WINDOW)
            return stages

        key = (frame, str(self.look_of(chain)), width if proxy is not None else None)
        return renderer, self._stages.get(key, compute)

    def light_index(self, light: str | None) -> int:
        """The index among the weights of the light named ``light`` (None or "": the first);
        RequestError for a name the inputs have no light of."""
        if not light:
            return 0
        if light not in self.lights:
            known = ", ".join(self.lights) if self.lights else "none: these inputs have one weight"
            raise RequestError(f"light must be one of the lights' names ({known}), got {light!r}")
        return self.lights[light]

    def light_labels(self, index: int) -> dict[str, str]:
        """The labels of the inputs the views t0, t1 and w show for the light ``index``."""
        if index == 0:
            return self.plain_labels
        specs = self.plan.specs
        return {**self.plain_labels, "t1": specs.paintings[index].label, "w": specs.weights[index].label}

    def view(self, frame: int, chain, view: str, width: int | None = None, proxy=None, light: int = 0) -> np.ndarray:
        """One 8-bit sRGB view of ``frame`` through ``chain``, ``width`` pixels wide (default:
        full resolution), cached; computed by ``proxy`` (see :meth:`proxy_chain`) when given.
        T0, T1 and W as read are shared by every chain; T1, W and W after the chain are those
        of the light ``light`` (its index among the weights)."""
        width = self.plan.width if width is None else width
        light = light if view in LIGHT_VIEWS else 0
        if view in PLAIN_VIEWS:
            label = self.light_labels(light)[view]

            # As read: no chain to run, and a proxy would be the same pixels (one area average).
            def plain():
                layer = self.loaders[label].load(frame)
                return self._shown(self.renderer(chain), layer.colour, width)

            return self._views.get((frame, label, width), plain)

        def compute():
            renderer, stages = self.stages(frame, chain, width, proxy)
            image = stages["weights_filtered"][light] if view == "w_filtered" else stages[view]
            return self._shown(renderer, image, width)

        return self._views.get((frame, str(self.look_of(chain)), view, light, width, proxy is not None), compute)

    def render(
        self,
        frame: int,
        chain,
        view: str = "composite",
        full: bool = False,
        fmt: str = "png",
        width: int | None = None,
        proxy: bool = False,
        light: str | None = None,
    ) -> tuple[bytes, bool]:
        """Encoded image bytes of one view, ``width`` pixels wide (default: the preview width;
        ``full``: full resolution), and whether they are a proxy (asked for with ``proxy``,
        given where the chain has one at that width); with several lights, T1 and W views of
        the light named ``light`` (default: the first)."""
        if view not in VIEWS:
            raise RequestError(f"view must be one of {', '.join(VIEWS)}, got {view!r}")
        index = self.light_index(light)
        if fmt not in FORMATS:
            raise RequestError(f"format must be png or jpeg, got {fmt!r}")
        width = self.width_of(width, full)
        by = self.proxy_chain(chain, width) if proxy and view not in PLAIN_VIEWS else None
        try:
            image = self.view(frame, chain, view, width, by, index)
        except filters.FilterError as exc:
            raise RequestError(f"frame {frame}: {exc}") from None
        if fmt == "png":
            # The render's own encoder (ISA-L deflate): several times faster than OpenCV's zlib
            # on a grainy 960 px frame, which is most of a proxy's time.
            return encode_png(image, level=1), by is not None
        import cv2

        # No chroma subsampling: W's colour is a weight per channel, and halving its colour
        # resolution would blur what the chain does to it.
        params = [cv2.IMWRITE_JPEG_QUALITY, 90, cv2.IMWRITE_JPEG_SAMPLING_FACTOR, cv2.IMWRITE_JPEG_SAMPLING_FACTOR_444]
        _, data = cv2.imencode(".jpg", cv2.cvtColor(image, cv2.COLOR_RGB2BGR), params)
        return data.tobytes(), by is not None

    # -- API ----------------------------------------------------------------------------------

    def state(self) -> dict:
        plan = self.plan
        return {
            "version": __version__,
            "inputs": {label: ip.source.describe() for label, ip in plan.inputs.items()},
            "frames": list(plan.frames),
            "frame": plan.frames[0],
            "width": plan.width,
            "height": plan.height,
            "preview_width": self.preview_width,
            "preview_widths": sorted({*(w for w in PREVIEW_WIDTHS if w < plan.width), self.width_of(None)}),
            "fps": frame_rate(plan.inputs, plan.options),
            "blend_space": plan.options.blend_space,
            "working_space": str(plan.working),
            "chain": str(self.initial_chain),
            "filters": chain_json(self.initial_chain),
            # Every weight with its chain (one, W, for T0, T1 and W), and a ramp's knots; with
            # several lights, each one's painting (what the T1 view shows of it).
            "weights": [
                {
                    "label": spec.label,
                    "light": spec.light,
                    "painting": plan.specs.paintings[k].label if self.lights else None,
                    "chain": str(chain),
                    "filters": chain_json(chain),
                }
                for k, (spec, chain) in enumerate(zip(plan.specs.weights, plan.weight_chains, strict=True))
            ],
            "ramp": None
            if plan.specs.ramp is None
            else {
                "knots": list(plan.specs.ramp.knots),
                "basis": str(plan.specs.ramp.basis),
                "paintings": [spec.label for spec in (plan.specs.base, *plan.specs.paintings)],
            },
            "save_path": str(self.save_path),
            "recipe_path": str(self.recipe_path),
            "command": self.command(self.initial_look),
            "presets": filters.describe_presets(),
        }

    def parsed(self, text: str) -> dict:
        chain = self.parse_chain(text)
        return {"chain": str(chain), "filters": chain_json(chain), "command": self._chain_command(chain)}

    def save(self, text: str) -> dict:
        """Write the chain file (atomically): the chain of W, or of the weight the page edits
        (the other weights keep theirs in the command); RequestError for a bad chain,
        BaryCompError if the file cannot be written."""
        chain = self.parse_chain(text)
        with self._save_lock:
            try:
                filters.save_chain(chain, self.save_path)
            except OSError as exc:
                raise BaryCompError(
                    f"cannot write the chain file ({exc.strerror or exc})", path=self.save_path
                ) from None
        return {
            "saved": str(self.save_path),
            "chain": str(chain),
            "command": self._chain_command(chain),
            "chain_file_command": self._chain_command(chain, str(self.save_path)),
        }

    def save_recipe(self, look: Look) -> dict:
        """Write the whole look as a recipe (atomically): every input, each weight's chain, a
        ramp's knots and the settings; BaryCompError if the file cannot be written."""
        with self._save_lock:
            save_recipe(look_recipe(self.inputs, self.options, look), self.recipe_path)  # BaryCompError if not
        return {
            "saved": str(self.recipe_path),
            "look": str(look),
            "command": self.command(look),
            "recipe_command": shlex.join(["bary-comp", "render", str(self.recipe_path)]),
        }


__all__ = ["TuneSession", "RequestError", "VIEWS", "FORMATS", "PREVIEW_WIDTHS", "chain_json"]
