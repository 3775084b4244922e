"""What a scene recipe holds: the ``[scene]`` table (the proxy scene, its paintings and how Blender
renders the passes) and the ``[objects.NAME]`` tables (per-object settings), beside the
``[render]`` and ``[output]`` tables of any recipe (how the passes are composited).

:class:`SceneOptions` is every setting of ``bary-comp scene`` that says what is rendered; its
fields have the names of the command's options (``--w-samples`` is ``w_samples``) and of the keys
of ``[scene]``. :data:`SCENE_SETTINGS` gives each key's kind and range; reading and writing follow it.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from bary_comp.filters import Chain
from bary_comp.objects import ObjectSettings
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe.model import Setting
from bary_comp.settings import (
    DEFAULT_PIXEL_FILTER_PX,
    DEFAULT_SCENE_SAMPLES,
    LightRig,
    PaintingSpace,
    Projection,
    SceneEngine,
    SceneLights,
)


@dataclass(frozen=True)
class SceneOptions:
    """What ``bary-comp scene`` renders, and how; the defaults are those of the command line."""

    scene: str = ""  # .blend, .glb/.gltf, .obj, .fbx, USD
    t0_painting: str | None = None
    t1_painting: str | None = None
    t0_painting_colorspace: PaintingSpace | None = None  # None: from the file (metadata, else convention)
    t1_painting_colorspace: PaintingSpace | None = None
    light_paintings: tuple[tuple[str, str], ...] = ()  # (light, painting): that light's own T1
    passes: str | None = None  # the passes folder (None: the cache's own)
    cache: str | None = None  # the cache folder (None: the user cache folder's bary-comp/scene-cache)
    engine: SceneEngine = SceneEngine.cycles
    samples: int = DEFAULT_SCENE_SAMPLES  # every pass's samples, unless its own is given
    t0_samples: int | None = None
    t1_samples: int | None = None
    w_samples: int | None = None
    seed: int = 0
    animated_seed: bool = False
    resolution: tuple[int, int] | None = None  # None: the scene's
    camera: str | None = None  # None: the scene's camera
    pixel_filter_px: float = DEFAULT_PIXEL_FILTER_PX
    threads: int = 0  # Blender's render threads; 0: one per core
    projection: Projection = Projection.camera
    projection_camera: str | None = None  # sticky: None is the render camera
    projection_frame: int | None = None  # sticky: None is the first frame rendered
    lights: SceneLights = SceneLights.combined
    caustics: bool = False
    light_rig: LightRig | None = None  # None: sun-arc when the scene has no light, else none

    def samples_of(self, pass_kind: str) -> int:
        """The samples of pass ``T0``, ``T1`` (and a light's ``T1_<light>``) or ``W`` (and its parts)."""
        own = {"T0": self.t0_samples, "T1": self.t1_samples, "W": self.w_samples}[pass_kind]
        return self.samples if own is None else own


#: The keys of ``[scene]``: a field of SceneOptions each (``light_paintings`` is a table of its own
#: kind, ``chain`` the composite's W chain).
SCENE_SETTINGS: tuple[Setting, ...] = (
    Setting("scene", "scene", "path"),
    Setting("t0_painting", "scene", "path", optional=True),
    Setting("t1_painting", "scene", "path", optional=True),
    Setting("t0_painting_colorspace", "scene", PaintingSpace, optional=True),
    Setting("t1_painting_colorspace", "scene", PaintingSpace, optional=True),
    Setting("passes", "scene", "path", optional=True),
    Setting("cache", "scene", "path", optional=True),
    Setting("engine", "scene", SceneEngine),
    Setting("samples", "scene", "int", low=1),
    Setting("t0_samples", "scene", "int", optional=True, low=1),
    Setting("t1_samples", "scene", "int", optional=True, low=1),
    Setting("w_samples", "scene", "int", optional=True, low=1),
    Setting("seed", "scene", "int", low=0),
    Setting("animated_seed", "scene", "bool"),
    Setting("resolution", "scene", "resolution", optional=True),
    Setting("camera", "scene", "str", optional=True),
    Setting("pixel_filter_px", "scene", "float", low=0, high=100),
    Setting("threads", "scene", "int", low=0),
    Setting("projection", "scene", Projection),
    Setting("projection_camera", "scene", "str", optional=True),
    Setting("projection_frame", "scene", "int", optional=True),
    Setting("lights", "scene", SceneLights),
    Setting("caustics", "scene", "bool"),
    Setting("light_rig", "scene", LightRig, optional=True),
)
SCENE_KEYS = (*(s.name for s in SCENE_SETTINGS), "light_paintings", "chain")


@dataclass(frozen=True)
class SceneRecipe:
    """A scene recipe: the scene and its passes, per-object settings, and the composite's
    settings, W chain and output (``None``: the recipe names none)."""

    scene: SceneOptions
    objects: Mapping[str, ObjectSettings] = field(default_factory=dict)
    options: RenderOptions = RenderOptions()
    output: str | None = None

    @property
    def chain(self) -> Chain | None:
        chain = self.options.chain
        return chain if isinstance(chain, Chain) and len(chain) else None
