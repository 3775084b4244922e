"""The OCIO config: OIIO's built-in one unless ``--ocio`` or ``$OCIO`` names another."""

from __future__ import annotations

import difflib
import os
from dataclasses import dataclass, field
from functools import lru_cache

from bary_comp.colour.file_primaries import FilePrimaries
from bary_comp.errors import UsageError

SRGB = "sRGB Encoded Rec.709 (sRGB)"
LINEAR_REC709 = "Linear Rec.709 (sRGB)"


@dataclass(frozen=True)
class ColourConfig:
    """A loaded OCIO config; ``path`` is passed to every OIIO colour call ('' = default)."""

    path: str = ""
    _cfg: object = field(default=None, compare=False, repr=False)

    @property
    def cfg(self):
        return self._cfg

    def names(self) -> tuple[str, ...]:
        return tuple(self.cfg.getColorSpaceNames())

    def resolve(self, name: str, *, option: str) -> str:
        """Canonical name of ``name`` (a name or alias), or a UsageError listing close names."""
        names = self.names()
        resolved = self.cfg.resolve(name)
        if resolved in names:
            return resolved
        lowered = {n.lower(): n for n in names}
        if name.lower() in lowered:
            return lowered[name.lower()]
        close = difflib.get_close_matches(name, names, n=3, cutoff=0.4)
        hint = f" Did you mean: {', '.join(close)}?" if close else ""
        raise UsageError(
            f"{option}: unknown colour space {name!r} in the OCIO config "
            f"({self.path or 'built-in'}).{hint} Valid names: {', '.join(names)}"
        )

    # Spaces of a file's own primaries (colour.file_primaries) are linear colour, not in the config.
    def is_data(self, name: str) -> bool:
        return FilePrimaries.parse(name) is None and bool(self.cfg.isData(name))

    def is_linear(self, name: str) -> bool:
        return FilePrimaries.parse(name) is not None or bool(self.cfg.isColorSpaceLinear(name))

    def chromaticities(self, name: str) -> tuple[float, ...] | None:
        chroma = self.exact_chromaticities(name)
        return tuple(round(c, 4) for c in chroma) if chroma else None

    def exact_chromaticities(self, name: str) -> tuple[float, ...] | None:
        """Primaries and white as stored (float32 values), for matrices."""
        own = FilePrimaries.parse(name)
        if own is not None:
            return own.chromaticities
        chroma = self.cfg.get_chromaticities(name)
        return tuple(float(c) for c in chroma) if chroma else None

    def equivalent(self, a: str, b: str) -> bool:
        if a == b:
            return True
        if FilePrimaries.parse(a) is not None or FilePrimaries.parse(b) is not None:
            return False
        return bool(self.cfg.equivalent(a, b))

    def space_with(
        self, chromaticities: tuple[float, ...], *, linear: bool, prefer: tuple[str, ...] = ()
    ) -> str | None:
        """A colour space with these primaries and white, linear or sRGB-encoded."""
        target = tuple(round(c, 4) for c in chromaticities)
        candidates = [n for n in (*prefer, *self.names()) if n in self.names()]
        for name in candidates:
            if self.is_data(name) or self.chromaticities(name) != target:
                continue
            if linear and self.is_linear(name):
                return name
            if not linear and "srgb" in name.lower() and "display" not in name.lower():
                return name
        return None

    def displays(self) -> tuple[str, ...]:
        return tuple(self.cfg.getDisplayNames())

    def views(self, display: str) -> tuple[str, ...]:
        return tuple(self.cfg.getViewNames(display))


@lru_cache(maxsize=4)
def load_config(path: str | None = None) -> ColourConfig:
    """``path``, else ``$OCIO``, else OIIO's built-in config."""
    import OpenImageIO as oiio

    chosen = path or os.environ.get("OCIO", "")
    if chosen and not chosen.startswith("ocio://") and not os.path.isfile(chosen):
        source = "--ocio" if path else "$OCIO"
        raise UsageError(f"{source}: OCIO config not found: {chosen}")
    cfg = oiio.ColorConfig(chosen)
    if cfg.getNumColorSpaces() == 0:
        raise UsageError(
            f"OCIO config {chosen or 'built-in'} could not be loaded: {cfg.geterror() or 'no colour spaces'}"
        )
    return ColourConfig(path=chosen, _cfg=cfg)
