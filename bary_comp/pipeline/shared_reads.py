"""A file several inputs name, opened and decoded once per frame for all of them.

The lights of one multilayer W (light groups, ``--w-layers 'Combined_*'``) are inputs of their
own, each with its layer's channels of the same file. Read apart, each light would open that
file and decode its chunks (an EXR chunk holds every channel) once per frame: K decodes for K
lights. Here the inputs that read one file (and part, in one pixel format) at a frame form a
group; the union of their channels is read once and each input takes its own channels from it,
the values those channels give read alone (the same reader, format and placement in the
display window), so a frame's pixels do not depend on the sharing.

- Whole frames (:meth:`SharedReads.whole`): the union is decoded by the first input of the
  group that asks and kept until every input of the group has taken its channels (a few frames
  at most); an input that asks again for a frame it took reads it alone.
- Bands (:class:`RowShares`, one per group of frames rendered band by band): one row reader of
  the union per file and frame; rows read for one input wait for the others until the band
  loop lets them go (``keep_from``). An input asking for rows already let go reads them alone.

Stills, held frames (decoded once per render by their loader) and videos are not shared.
"""

from __future__ import annotations

import threading
from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, replace

import numpy as np

from bary_comp.io.channels import Selection
from bary_comp.io.probe import Part
from bary_comp.io.read import RowReader, pixel_format, read_pixels
from bary_comp.pipeline.input_plan import InputPlan
from bary_comp.pipeline.inputs import Role

# Whole frames decoded for a group and not yet taken by all of it (a temporal neighbour read
# ahead for one light waits for the others until its frame is rendered): the oldest go beyond
# this many, and their other members decode them again.
_KEPT_WHOLE = 4


def keeps_alpha(plan: InputPlan, alpha: bool) -> bool:
    """Whether an input's alpha is read: it has one, the output keeps alpha (``alpha``) and the
    input is no weight (the weights are W's colour channels)."""
    return alpha and plan.has_alpha and plan.role is not Role.weight


def read_selection(plan: InputPlan, source_frame: int, keeps: bool) -> Selection:
    """The channels an input reads of a source frame: its selection, without alpha unless
    ``keeps`` (:func:`keeps_alpha`)."""
    selection = plan.selection[source_frame]
    return selection if keeps or selection.alpha is None else replace(selection, alpha=None)


@dataclass(frozen=True)
class Group:
    """The inputs that read one file at a frame: ``path``, ``part``, the ``union`` of their
    channels (read in one pixel format) and each member's own selection."""

    path: str
    part: Part
    union: Selection
    members: Mapping[str, Selection]

    def take(self, label: str, pixels: np.ndarray) -> np.ndarray:
        """``label``'s channels of pixels read with the union's selection (a new array)."""
        order = self.union.indices
        return np.ascontiguousarray(pixels[:, :, [order.index(i) for i in self.members[label].indices]])


class SharedReads:
    """The groups of the inputs ``plans`` (by label; ``alpha``: the output keeps alpha), and the
    whole frames decoded for them."""

    def __init__(self, plans: Mapping[str, InputPlan], *, alpha: bool):
        self._plans = dict(plans)
        self._keeps = {label: keeps_alpha(p, alpha) for label, p in plans.items()}
        # Held frames (a source frame serving several) are decoded once by their loader.
        self._held = {
            label: {sf for sf, n in Counter(p.frame_map.values()).items() if n > 1} for label, p in plans.items()
        }
        self._groups: dict[int, dict[str, Group]] = {}
        self._lock = threading.Lock()
        self._whole: dict[tuple, _Whole] = {}

    def group(self, label: str, frame: int) -> Group | None:
        """The group ``label`` reads its file with at ``frame``; None when no other input reads
        that file then (or the frame is a still's, a held one, a video's or black)."""
        with self._lock:
            groups = self._groups.get(frame)
            if groups is None:
                groups = self._groups[frame] = _groups_at(self._plans, self._held, self._keeps, frame)
                if len(self._groups) > 4 * _KEPT_WHOLE:  # frames go by: forget the oldest
                    del self._groups[next(iter(self._groups))]
        return groups.get(label)

    def whole(self, label: str, frame: int) -> np.ndarray | None:
        """``label``'s channels of its file at ``frame`` over the display window, as
        :func:`~bary_comp.io.read.read_pixels` reads them, the file decoded once for its group;
        None when the input reads its file alone."""
        group = self.group(label, frame)
        if group is None:
            return None
        key = (frame, group.path, group.part.index)
        with self._lock:
            entry = self._whole.get(key)
            if entry is not None and label in entry.taken:
                return None  # a member reads the frame again (a temporal neighbour): alone
            if entry is None:
                entry = self._whole[key] = _Whole(group)
                while len(self._whole) > _KEPT_WHOLE:
                    del self._whole[next(iter(self._whole))]
        pixels = entry.pixels()
        with self._lock:
            entry.taken.add(label)
            if entry.taken >= set(group.members) and self._whole.get(key) is entry:
                del self._whole[key]
        return group.take(label, pixels)


class _Whole:
    """A group's union of channels of one frame, decoded by the first member that asks."""

    def __init__(self, group: Group):
        self.group = group
        self.taken: set[str] = set()
        self._lock = threading.Lock()
        self._pixels: np.ndarray | None = None

    def pixels(self) -> np.ndarray:
        with self._lock:
            if self._pixels is None:
                self._pixels = read_pixels(self.group.path, self.group.union, self.group.part)
            return self._pixels


def _groups_at(
    plans: Mapping[str, InputPlan], held: Mapping[str, set], keeps: Mapping[str, bool], frame: int
) -> dict[str, Group]:
    """Each label's group at ``frame``, for the labels that share their file with another."""
    readers: dict[tuple, dict[str, Selection]] = {}
    parts: dict[tuple, tuple[str, Part]] = {}
    for label, plan in plans.items():
        if plan.source.is_still or plan.source.is_video:
            continue
        source_frame = plan.frame_map.get(frame)
        if source_frame is None or source_frame in held[label]:
            continue  # black, or a held frame: decoded once by its loader
        props = plan.props[source_frame]
        selection = read_selection(plan, source_frame, keeps[label])
        if selection.integer_ids:
            continue
        part = props.parts[selection.part]
        key = (props.path, part.index, pixel_format(selection, part))
        readers.setdefault(key, {})[label] = selection
        parts[key] = (props.path, part)
    groups: dict[str, Group] = {}
    for key, members in readers.items():
        if len(members) < 2:
            continue
        path, part = parts[key]
        indices = tuple(sorted({i for s in members.values() for i in s.indices}))
        union = Selection(part.index, indices, None, tuple(part.channels[i] for i in indices), False)
        if pixel_format(union, part) != key[2]:
            continue  # the union reads in another format than its members do alone
        group = Group(path, part, union, members)
        groups.update(dict.fromkeys(members, group))
    return groups


class RowShares:
    """The shared row readers of a group of frames rendered band by band: one per file and
    frame that several inputs read (the loaders' :class:`SharedReads`), opened on first use."""

    def __init__(self, shared: SharedReads | None):
        self._shared = shared
        self._open: dict[tuple, _SharedRows] = {}

    def reader(self, label: str, frame: int) -> SharedRowReader | None:
        """A reader of ``label``'s rows at ``frame`` through its group's shared reader; None
        when it reads its file alone."""
        group = self._shared.group(label, frame) if self._shared is not None else None
        if group is None:
            return None
        key = (frame, group.path, group.part.index)
        rows = self._open.get(key)
        if rows is None:
            rows = self._open[key] = _SharedRows(group)
        return SharedRowReader(rows, label)

    def keep_from(self, row: int, frame: int | None = None) -> None:
        """Let go of the rows above ``row`` (of ``frame``'s files, or every frame's): no reader
        asks for them again."""
        for (f, _, _), rows in self._open.items():
            if frame is None or f == frame:
                rows.keep_from(row)

    def close(self) -> None:
        for rows in self._open.values():
            rows.close()
        self._open.clear()


class _SharedRows:
    """Rows of a group's union of channels, read forward once, kept from ``start`` on."""

    def __init__(self, group: Group):
        self.group = group
        self._reader: RowReader | None = None
        self._pixels: np.ndarray | None = None
        self.start = self.end = 0

    def rows(self, y0: int, y1: int) -> np.ndarray:
        """The union's rows ``[y0, y1)``, ``y0`` at or below ``end`` and at or after ``start``."""
        if y1 > self.end:
            if self._reader is None:
                self._reader = RowReader(self.group.path, self.group.union, self.group.part)
            begin = max(y0, self.end)
            fresh = self._reader.rows(begin, y1)
            if self._pixels is None or begin > self.end:  # rows skipped: kept from here on
                self._pixels, self.start = fresh, begin
            else:
                self._pixels = np.concatenate([self._pixels, fresh])
            self.end = y1
        assert self._pixels is not None, "rows were read"
        return self._pixels[y0 - self.start : y1 - self.start]

    def keep_from(self, row: int) -> None:
        if self._pixels is None or row <= self.start:
            return
        if row >= self.end:
            self._pixels, self.start = None, self.end
        else:
            self._pixels, self.start = self._pixels[row - self.start :], row

    def close(self) -> None:
        self._pixels = None
        if self._reader is not None:
            self._reader.close()
            self._reader = None


class SharedRowReader:
    """One input's rows through its group's shared reader, with :class:`RowReader`'s interface;
    rows the shared reader has let go are read from a reader of the input's own."""

    def __init__(self, rows: _SharedRows, label: str):
        self._rows, self._label = rows, label
        self._own: RowReader | None = None

    def rows(self, y0: int, y1: int) -> np.ndarray:
        group = self._rows.group
        if self._own is None and y0 < self._rows.start:
            self._own = RowReader(group.path, group.members[self._label], group.part)
        if self._own is not None:
            return self._own.rows(y0, y1)
        return group.take(self._label, self._rows.rows(y0, y1))

    def close(self) -> None:
        if self._own is not None:
            self._own.close()
