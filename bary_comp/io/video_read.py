"""Frames of a video input, decoded as they are asked for, frame-exact.

One decoder per input stays open and moves forward while frames are asked in order (the render
asks them nearly in order: a few frames are in flight on the worker threads at once). A frame
behind the decoder, or past a key frame ahead of it, is reached by seeking to the nearest key
frame at or before it and decoding forward to its timestamp, so any frame decodes to the same
pixels whichever frames were decoded before: farm chunks are byte-identical to one run.

Decoding is serialised by a lock (a decoder is a sequential state machine); the frames decoded
on the way to the one asked for are kept in a small cache of their planes (Y'CbCr at its own
size, not float RGB) for the workers and temporal windows about to ask for them. The conversion
to float32 RGB runs outside the lock, in the worker that asked. Memory does not grow with the
video: at most ``cache_frames`` frames are kept.
"""

from __future__ import annotations

import bisect
import threading
from collections import OrderedDict
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from bary_comp.errors import ImageReadError
from bary_comp.io.video_probe import VideoProps, av_error_text
from bary_comp.io.yuv import Planes, planes_of, planes_to_rgb

if TYPE_CHECKING:
    from av import VideoFrame, VideoStream
    from av.container import InputContainer


class VideoDecoder:
    def __init__(self, props: VideoProps, *, cache_frames: int = 8):
        self.props = props
        self._cache_frames = max(2, cache_frames)
        self._lock = threading.Lock()
        self._cache: OrderedDict[int, Planes] = OrderedDict()
        self._index = {pts: i for i, pts in enumerate(props.frame_pts)}
        self._container: InputContainer | None = None
        self._stream: VideoStream | None = None
        self._frames: Iterator[VideoFrame] | None = None  # the decoder's output, a generator
        self._next: int | None = None  # index of the frame it yields next, when known

    def read(self, index: int, channels: int) -> np.ndarray:
        """Frame ``index`` (0-based, presentation order) as float32 ``H x W x channels`` RGB(A)."""
        with self._lock:
            planes = self._planes(index)
        rgb = planes_to_rgb(planes, self.props.matrix, self.props.full_range)
        return rgb if rgb.shape[2] == channels else np.ascontiguousarray(rgb[:, :, :channels])

    def close(self) -> None:
        with self._lock:
            if self._container is not None:
                self._container.close()
            self._container = self._frames = self._next = None
            self._cache.clear()

    def _planes(self, index: int) -> Planes:
        known = self._cache.get(index)
        if known is not None:
            self._cache.move_to_end(index)
            return known
        if self._container is None:
            self._open()
        if self._next is None or index < self._next or self._key_between(self._next, index):
            return self._seek_to(index)
        planes = self._decode_to(index)
        return planes if planes is not None else self._seek_to(index)

    def _key_between(self, start: int, index: int) -> bool:
        """Whether a key frame after ``start`` and at most ``index`` is nearer than decoding on."""
        keys = self.props.key_frames
        return bisect.bisect_right(keys, index) > bisect.bisect_right(keys, start)

    def _open(self) -> None:
        import av

        path = self.props.path
        try:
            container = self._container = av.open(path)
        except (av.FFmpegError, OSError) as exc:
            raise ImageReadError(f"cannot open the video ({av_error_text(exc)})", path=path) from None
        stream = container.streams[self.props.stream_index]
        assert isinstance(stream, av.VideoStream), "the probe chose a video stream"
        self._stream = stream
        stream.thread_type = "AUTO"  # FFmpeg's frame threads: the decoder is the serial part

    def _seek_to(self, index: int) -> Planes:
        """Seek to the key frame at or before ``index`` and decode forward to it. A decoder may
        start after the key frame the container names (HEVC skips the leading pictures of an
        open GOP), so each try that lands past ``index`` starts further back."""
        import av

        back = 0
        while True:
            start = max(0, index - back)
            keys = self.props.key_frames
            key = keys[max(0, bisect.bisect_right(keys, start) - 1)] if keys else 0
            assert self._container is not None and self._stream is not None, "opened before seeking"
            try:
                self._container.seek(self.props.frame_pts[key], stream=self._stream, backward=True, any_frame=False)
            except av.FFmpegError as exc:
                raise ImageReadError(f"cannot seek in the video ({av_error_text(exc)})", path=self.props.path) from None
            self._frames = self._container.decode(self._stream)
            self._next = None
            planes = self._decode_to(index)
            if planes is not None:
                return planes
            if start == 0:
                raise ImageReadError(f"frame {index + 1} of the video cannot be decoded", path=self.props.path)
            back = max(1, 2 * back) if back else max(1, index - key + 1)

    def _decode_to(self, index: int) -> Planes | None:
        """Decode forward to ``index``, keeping the frames on the way; None when the decoder
        passes it without giving it (it started too late)."""
        import av

        path = self.props.path
        assert self._frames is not None, "a seek starts the decoder"
        while True:
            try:
                frame = next(self._frames, None)
            except av.FFmpegError as exc:
                raise ImageReadError(
                    f"cannot decode frame {self._position(index)} of the video ({av_error_text(exc)})", path=path
                ) from None
            if frame is None:
                raise ImageReadError(f"the video ends before its frame {index + 1} (it was read to the end)", path=path)
            stamp = frame.pts if frame.pts is not None else frame.best_effort_timestamp
            found = self._index.get(stamp) if stamp is not None else None
            if found is None:
                continue  # a frame outside the stream's list (a discarded lead-in)
            self._next = found + 1
            if frame.is_corrupt:
                raise ImageReadError(f"frame {found + 1} of the video is damaged", path=path)
            if found > index:
                return None
            planes = planes_of(frame)
            self._keep(found, planes)
            if found == index:
                return planes

    def _position(self, index: int) -> int:
        return (self._next if self._next is not None else index) + 1

    def _keep(self, index: int, planes: Planes) -> None:
        self._cache[index] = planes
        self._cache.move_to_end(index)
        while len(self._cache) > self._cache_frames:
            self._cache.popitem(last=False)
