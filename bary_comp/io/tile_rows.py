"""Rows of a tiled image, decoded a row of tiles at a time.

Bands of rows rarely end on a tile boundary (128-row bands over 96-row tiles, or a data window
that starts mid-tile), so the tile rows a band decoded last are kept: the next band takes what it
shares with them from there, and every tile is decoded once per frame. Memory stays at one band's
tile rows, whatever the image's size.
"""

from __future__ import annotations

import numpy as np

from bary_comp.io.probe import Part


class TileRows:
    """Absolute rows of a tiled part's level 0 (its image), whole data-window width, channels
    ``first .. last``; rows are asked for in increasing order."""

    def __init__(self, inp, part: Part, first: int, last: int, pixel_format):
        self._inp, self._part = inp, part
        self._channels, self._format = (first, last), pixel_format
        self._kept: np.ndarray | None = None  # the tile rows read last, absolute rows top .. end
        self._top = self._end = 0

    def rows(self, r0: int, r1: int) -> np.ndarray | None:
        """Rows ``r0 .. r1`` (within the data window), or None when OpenImageIO fails."""
        if self._kept is not None and self._top <= r0 and r1 <= self._end:
            return self._kept[r0 - self._top : r1 - self._top]
        shared = self._kept is not None and self._top <= r0 < self._end
        # Tile rows start at the data window's top; the last one may be short.
        x, y, w, h = self._part.data_window
        assert self._part.tile_size is not None, "a tiled part"
        tile_h = self._part.tile_size[1]
        begin = self._end if shared else y + (r0 - y) // tile_h * tile_h
        end = min(y + h, y + -(-(r1 - y) // tile_h) * tile_h)
        first, last = self._channels
        fresh = self._inp.read_tiles(self._part.index, 0, x, x + w, begin, end, 0, 1, first, last, self._format)
        if fresh is None or self._inp.has_error:
            return None
        fresh = np.asarray(fresh)
        if fresh.ndim == 2:
            fresh = fresh[:, :, None]
        if shared and self._kept is not None:
            pixels = np.concatenate([self._kept[r0 - self._top :], fresh[: r1 - begin]])
        else:
            pixels = fresh[r0 - begin : r1 - begin]
        self._kept, self._top, self._end = fresh, begin, end
        return pixels
