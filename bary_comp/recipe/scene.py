"""Scene recipes: a ``[scene]`` table, ``[objects.NAME]`` tables and the composite's ``[render]``
and ``[output]`` tables, read with the line of every problem and written back without loss.

    version = 1
    [scene]
    scene = "lily.blend"            # relative to the recipe's folder, as every path
    t0_painting = "shadow.png"
    t1_painting = "lit.png"
    w_samples = 64
    lights = "separate"
    chain = "blur=sigma_px=2"       # the composite's W chain
    [scene.light_paintings]
    key = "lit_key.png"
    [objects.water]
    reflection = 0.6
    [output]
    path = "lily.mp4"

``bary-comp scene RECIPE`` renders it; its options override the recipe's.
"""

from __future__ import annotations

import os
import tomllib
from pathlib import Path
from typing import Any

from bary_comp.errors import UsageError
from bary_comp.io.tempfiles import write_atomic
from bary_comp.objects import KEYS as OBJECT_KEYS
from bary_comp.objects import ObjectSettings, settings_of
from bary_comp.pipeline.options import RenderOptions
from bary_comp.recipe.lines import Key
from bary_comp.recipe.model import FORMAT_VERSION, MARKER, normal_chain, with_paths
from bary_comp.recipe.read import MISSING, Reader
from bary_comp.recipe.scene_model import SCENE_KEYS, SCENE_SETTINGS, SceneOptions, SceneRecipe
from bary_comp.recipe.write import plain_value, relative_to, settings_lines, toml_pairs, toml_string

_TOP_KEYS = ("version", "scene", "objects", "render", "output")
_DEFAULT = SceneOptions()


def is_scene_recipe(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a TOML file with a ``[scene]`` table (unreadable files are not)."""
    try:
        return isinstance(tomllib.loads(Path(path).read_text(encoding="utf-8-sig")).get("scene"), dict)
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return False


def _resolution(reader: Reader, table: dict, key: Key) -> tuple[int, int] | None:
    value = table.get(key[-1], MISSING)
    if value is MISSING:
        return None
    ok = (
        isinstance(value, list)
        and len(value) == 2
        and all(isinstance(v, int) and not isinstance(v, bool) and 0 < v <= 65536 for v in value)
    )
    if not ok:
        reader.problem(key, f"must be [width, height] in pixels (1 to 65536 each), got {value!r}")
        return None
    return (value[0], value[1])


def _scene(reader: Reader, data: dict) -> tuple[dict[str, Any], Any]:
    """The fields of SceneOptions ``[scene]`` gives, and its W chain."""
    key: Key = ("scene",)
    table = reader.table(data, key, required=True)
    reader.keys(table, key, SCENE_KEYS, "[scene]")
    values: dict[str, Any] = {}
    for s in SCENE_SETTINGS:
        at = key + (s.name,)
        if s.kind == "resolution":
            found = _resolution(reader, table, at)
            if found is not None:
                values[s.name] = found
            continue
        got = reader.value(table, at, s.kind, required=s.name == "scene", low=s.low, high=s.high)
        if got is not MISSING:
            values[s.name] = got
    paintings = reader.table(table, key + ("light_paintings",))
    pairs = []
    for light in paintings:
        got = reader.value(paintings, key + ("light_paintings", light), "path", required=True)
        if got is not MISSING:
            pairs.append((light, got))
    values["light_paintings"] = tuple(pairs)
    return values, reader.chain(table, key + ("chain",))


def _objects(reader: Reader, data: dict) -> dict[str, ObjectSettings]:
    """``[objects.NAME]`` tables, each key checked where it is written."""
    key: Key = ("objects",)
    out: dict[str, ObjectSettings] = {}
    for name, table in reader.table(data, key).items():
        at = key + (name,)
        if not isinstance(table, dict):
            reader.problem(at, f"must be a table ([objects.{name}]) of {', '.join(OBJECT_KEYS)}")
            continue
        settings = ObjectSettings()
        for k, v in table.items():
            where = f"objects.{name}"
            try:
                settings = settings.merged(settings_of({k: v}, where))
            except UsageError as exc:
                reader.problem(at + (k,), exc.message.removeprefix(f"{where}: "))
        out[name] = settings
    return out


def loads_scene_recipe(text: str, source: str = "<recipe>", *, folder: str | os.PathLike = ".") -> SceneRecipe:
    """Parse a scene recipe; errors name ``source`` and the line; relative paths are relative to ``folder``."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise UsageError(f"not a valid TOML recipe: {exc}", path=source) from None
    reader = Reader(text, os.path.abspath(folder))
    reader.keys(data, (), _TOP_KEYS, "top-level (a scene recipe)")
    version = data.get("version", FORMAT_VERSION)
    if isinstance(version, bool) or version != FORMAT_VERSION:
        reader.problem(("version",), f"{version!r} is not supported; valid: {FORMAT_VERSION}")
    scene, chain = _scene(reader, data)
    objects = _objects(reader, data)
    values: dict[str, Any] = {}
    output = reader.settings(data, values)
    if reader.problems:
        problems = reader.problems
        error = UsageError(
            problems[0]
            if len(problems) == 1
            else f"{len(problems)} problems in the recipe:\n  " + "\n  ".join(problems),
            path=source,
        )
        error.problems = [UsageError(p, path=source) for p in problems]
        raise error
    return SceneRecipe(SceneOptions(**scene), objects, RenderOptions(**values, chain=chain), output)


def load_scene_recipe(path: str | os.PathLike) -> SceneRecipe:
    """Read a scene recipe file (relative paths in it are relative to its folder)."""
    try:
        text = Path(path).read_bytes().decode("utf-8-sig")
    except OSError as exc:
        raise UsageError(f"cannot read the recipe ({exc.strerror or exc})", path=path) from None
    except UnicodeDecodeError:
        raise UsageError("the recipe is not UTF-8 text", path=path) from None
    return loads_scene_recipe(text, os.fspath(path), folder=os.path.dirname(os.path.abspath(path)))


def _key(name: str) -> str:
    """A TOML key: bare when it can be, else quoted."""
    bare = name and all(c.isascii() and (c.isalnum() or c in "_-") for c in name)
    return name if bare else toml_string(name)


def scene_recipe_toml(recipe: SceneRecipe, *, folder: str | os.PathLike | None = None) -> str:
    """The scene recipe's TOML text; with ``folder``, paths inside it relative to it."""
    path = relative_to(folder)
    scene = recipe.scene
    pairs: list[tuple[str, object]] = []
    for s in SCENE_SETTINGS:
        value = getattr(scene, s.name)
        if s.name == "scene" or value != getattr(_DEFAULT, s.name):
            pairs.append((s.name, plain_value(value, s.kind, path)))
    chain = with_paths(normal_chain(recipe.options.chain), path)
    if chain is not None:
        pairs.append(("chain", str(chain)))
    lines = [f"{MARKER}: bary-comp scene THIS_FILE renders it", f"version = {FORMAT_VERSION}", "", "[scene]"]
    lines += toml_pairs(pairs)
    if scene.light_paintings:
        lines += ["", "[scene.light_paintings]"]
        lines += [f"{_key(light)} = {toml_string(path(p))}" for light, p in scene.light_paintings]
    for name, settings in recipe.objects.items():
        lines += ["", f"[objects.{_key(name)}]", *toml_pairs(list(settings.items().items()))]
    lines += settings_lines(recipe.options, recipe.output, path)
    return "\n".join(lines) + "\n"


def save_scene_recipe(recipe: SceneRecipe, path: str | os.PathLike) -> None:
    """Write ``recipe`` to ``path`` (atomically), paths inside its folder relative to it."""
    folder = os.path.dirname(os.path.abspath(path))
    write_atomic(os.fspath(path), scene_recipe_toml(recipe, folder=folder).encode("utf-8"))


__all__ = [
    "SceneOptions",
    "SceneRecipe",
    "is_scene_recipe",
    "load_scene_recipe",
    "loads_scene_recipe",
    "save_scene_recipe",
    "scene_recipe_toml",
]
