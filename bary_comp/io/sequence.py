"""Image sequences on disk: notation, discovery and frame sets.

Notation follows fileseq with the hash-1 pad style, as in Nuke and Blender: each ``#`` or ``@`` is
one digit (``lily.####.exr`` is four digits), ``%04d`` and ``$F4`` give the width explicitly, and
a frame range may be written in the pattern (``lily.1001-1048####.exr``). Frames wider than the
padding (frame 10000 of ``lily.####.exr``) belong to the sequence; a number padded to another
width (``lily.00001.exr``) does not.
"""

from __future__ import annotations

import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import fileseq

from bary_comp.errors import InputError, UsageError
from bary_comp.io.formats import is_image_name, is_video_name

MAX_FRAME = 999_999_999
_TOKEN = re.compile(r"^(#+|@+|%0?\d*d|\$F\d*)$")
_RANGE = re.compile(r"^(-?\d+(-(-?\d+)([x:y]\d+)?)?(,-?\d+(-(-?\d+)([x:y]\d+)?)?)*)?$")
_NUMBERED = re.compile(r"^(?P<head>.*?)(?P<digits>-?\d+)(?P<ext>\.[^.]+)$")


def parse_frames(text: str) -> tuple[int, ...]:
    """Parse a fileseq frame set (``1001-1048``, ``1-100x2``, ``1,5,9``) into sorted frames."""
    try:
        frame_set = fileseq.FrameSet(text.strip())
        frames = tuple(sorted({int(f) for f in frame_set}))
    except Exception as exc:  # noqa: BLE001 - fileseq raises ValueError, ArithmeticError and more
        raise UsageError(f"--frames: cannot parse {text!r} as a frame set ({exc_line(exc)})") from None
    if not frames:
        raise UsageError(f"--frames: {text!r} holds no frames")
    if frames[0] < -MAX_FRAME or frames[-1] > MAX_FRAME:
        raise UsageError(f"--frames: frame numbers must be within +/-{MAX_FRAME}")
    return frames


def exc_line(exc: BaseException) -> str:
    return str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__


def format_frames(frames: Iterable[int]) -> str:
    """A compact frame-set string, e.g. ``1001-1024,1030``."""
    frames = sorted(set(frames))
    return fileseq.framesToFrameRange(frames, sort=False) if frames else "(none)"


@dataclass(frozen=True)
class FramePattern:
    """A sequence name: ``head`` + frame number padded to ``pad`` digits + ``tail``."""

    head: str
    pad: int
    tail: str
    declared: tuple[int, ...] | None = None  # frames written in the pattern itself

    def path(self, frame: int) -> str:
        sign = "-" if frame < 0 else ""
        return f"{self.head}{sign}{abs(frame):0{self.pad}d}{self.tail}"

    def __str__(self) -> str:
        return f"{self.head}{'#' * self.pad}{self.tail}"

    def matches_digits(self, digits: str) -> bool:
        body = digits.lstrip("-")
        if len(body) == self.pad:
            return True
        return len(body) > self.pad and not body.startswith("0")

    def scan(self) -> tuple[int, ...]:
        """Frames of this sequence present on disk."""
        folder, head_name = os.path.split(self.head)
        try:
            names = os.listdir(folder or ".")
        except OSError:
            return ()
        regex = re.compile(re.escape(head_name) + r"(-?\d+)" + re.escape(self.tail) + r"$")
        frames = []
        for name in names:
            m = regex.match(name)
            if m and self.matches_digits(m.group(1)):
                frames.append(int(m.group(1)))
        return tuple(sorted(frames))


def parse_pattern(text: str) -> FramePattern | None:
    """A FramePattern for sequence notation, or None when ``text`` holds no frame token."""
    try:
        seq = fileseq.FileSequence(text, pad_style=fileseq.PAD_STYLE_HASH1)
    except (ValueError, fileseq.FileSeqException):
        return None
    padding = seq.padding()
    # fileseq also reads a lone frame number ("lily.1001.exr") as a sequence; only an explicit
    # frame token makes a pattern.
    if not _TOKEN.match(padding) or padding not in os.path.basename(text):
        return None
    head = seq.dirname() + seq.basename()
    tail = seq.extension()
    middle = text[len(head) : len(text) - len(tail)] if text.startswith(head) and text.endswith(tail) else None
    if middle is None or not middle.endswith(padding) or not _RANGE.match(middle[: len(middle) - len(padding)]):
        return None
    frame_set = seq.frameSet()
    declared = None
    if frame_set is not None:
        declared = tuple(sorted({int(f) for f in frame_set}))
    pattern = FramePattern(head=head, pad=max(1, seq.zfill()), tail=tail, declared=declared)
    if text == str(pattern):
        return pattern
    # A name that does not read back the same way (such as a bare hidden '.#') is no pattern.
    again = parse_pattern(str(pattern))
    return pattern if again is not None and (again.head, again.pad, again.tail) == (head, pattern.pad, tail) else None


@dataclass(frozen=True)
class Source:
    """Where an input's frames come from: a sequence, one still image held for every frame, or a
    video file (its frames numbered from ``frames[0]``, see ``plan_video.number_videos``)."""

    label: str  # "T0", "T1" or "W"
    spec: str  # what the user gave
    pattern: FramePattern | None  # None for a still or a video
    still_path: str | None = None
    frames: tuple[int, ...] = ()  # frames on disk (sequences), frame numbers (videos, once numbered)
    video_path: str | None = None

    @property
    def is_still(self) -> bool:
        return self.pattern is None and self.video_path is None

    @property
    def is_video(self) -> bool:
        return self.video_path is not None

    def path(self, frame: int) -> str:
        if self.video_path is not None:
            return self.video_path
        if self.pattern is None:
            assert self.still_path is not None
            return self.still_path
        return self.pattern.path(frame)

    def describe(self) -> str:
        if self.video_path is not None:
            return f"{self.video_path} (video, frames {format_frames(self.frames)})"
        if self.pattern is None:
            return f"{self.still_path} (still)"
        return f"{self.pattern} ({format_frames(self.frames)})"


def _group_directory(folder: str) -> tuple[list[FramePattern | str], list[str]]:
    """Group a folder's image files into sequences; files without a frame number are stills."""
    names = sorted(n for n in os.listdir(folder) if not n.startswith(".") and is_image_name(n))
    groups: dict[tuple[str, str], list[str]] = {}
    stills: list[str] = []
    for name in names:
        m = _NUMBERED.match(name)
        if m is None:
            stills.append(os.path.join(folder, name))
            continue
        groups.setdefault((m.group("head"), m.group("ext")), []).append(m.group("digits"))
    found: list[FramePattern | str] = []
    for (head, ext), digit_list in groups.items():
        bodies = [d.lstrip("-") for d in digit_list]
        zero_padded = {len(b) for b in bodies if len(b) > 1 and b.startswith("0")}
        if len(zero_padded) > 1:
            # Two paddings of one name are two sequences; report each.
            for width in sorted(zero_padded):
                found.append(FramePattern(os.path.join(folder, head), width, ext))
            continue
        pad = zero_padded.pop() if zero_padded else min(len(b) for b in bodies)
        pattern = FramePattern(os.path.join(folder, head), pad, ext)
        found.append(pattern)
        # A number padded otherwise (x.0.png beside x.0001.png) is another sequence, not a file
        # to leave out silently: reported with the rest.
        strays = [d for d in digit_list if not pattern.matches_digits(d)]
        if strays:
            found.append(FramePattern(os.path.join(folder, head), min(len(d.lstrip("-")) for d in strays), ext))
    return found + stills, names


def resolve_source(label: str, spec: str) -> Source:
    """Turn a user's T0/T1/W argument into a Source, or raise InputError saying what was found."""
    if os.path.isdir(spec):
        try:
            found, names = _group_directory(spec)
        except OSError as exc:
            raise InputError(f"{label}: cannot list the directory ({exc.strerror})", path=spec) from None
        if not found:
            listing = ", ".join(sorted(os.listdir(spec))[:8]) or "nothing"
            raise InputError(f"{label}: no image sequence in this directory (found: {listing})", path=spec)
        if len(found) > 1:
            listed = "; ".join(
                f"{item} ({format_frames(item.scan())})" if isinstance(item, FramePattern) else f"{item} (still)"
                for item in found[:10]
            )
            raise InputError(
                f"{label}: the directory holds {len(found)} image sequences or stills: {listed}. "
                "Name one as a pattern, e.g. DIR/name.####.exr",
                path=spec,
            )
        item = found[0]
        if isinstance(item, str):
            return Source(label, spec, None, still_path=item)
        return Source(label, spec, item, frames=item.scan())
    if os.path.isfile(spec):
        if is_video_name(spec):
            return Source(label, spec, None, video_path=spec)
        return Source(label, spec, None, still_path=spec)
    pattern = parse_pattern(spec)
    if pattern is None:
        raise InputError(f"{label}: no such file, directory or sequence pattern", path=spec)
    frames = pattern.scan()
    if not frames and not pattern.declared:
        raise InputError(f"{label}: no files match the sequence {pattern}", path=spec)
    if pattern.declared is not None:
        return Source(label, spec, pattern, frames=tuple(f for f in pattern.declared if f in set(frames)))
    return Source(label, spec, pattern, frames=frames)


def output_pattern(spec: str, frames: Sequence[int]) -> FramePattern | None:
    """The pattern of an image-sequence output, or None for a single-file output.

    A multi-frame run needs a frame token in the output name.
    """
    pattern = parse_pattern(spec)
    if pattern is not None and pattern.declared is not None:
        raise UsageError(f"-o: an output pattern takes no frame range ({spec}); use --frames")
    if pattern is None and len(frames) > 1:
        raise UsageError(
            f"-o: {spec} has no frame token for a {len(frames)}-frame run; "
            "use a pattern such as out/name.####.exr or a video file"
        )
    return pattern
