"""The encoder's own memory levers: x264's lookahead and thread count reach the encoder.

x264 writes the settings it ran with into the stream (an SEI message, ``options: ...``), so the
file itself says what it was given."""

from __future__ import annotations

import numpy as np
import pytest

from bary_comp.io.video_write import CODECS, VideoWriter


def encode(path, **settings) -> bytes:
    writer = VideoWriter(
        str(path),
        width=64,
        height=128,
        fps=24,
        codec=CODECS["h264"],
        crf=18,
        preset="medium",
        has_alpha=False,
        **settings,
    )
    for i in range(3):
        y = np.full((128, 64), 16 + 10 * i, np.uint8)
        c = np.full((64, 32), 128, np.uint8)
        writer.write_planes([y, c, c])
    writer.close()
    return path.read_bytes()


@pytest.mark.parametrize("lookahead, threads", [(7, 2), (20, 1), (None, 2)])
def test_x264_runs_with_the_lookahead_and_threads_given(tmp_path, lookahead, threads):
    stream = encode(tmp_path / "c.mp4", lookahead_frames=lookahead, threads=threads)
    options = stream[stream.index(b"options: ") :].split(b"\0")[0].decode("ascii").split()
    assert f"threads={threads}" in options
    assert f"rc_lookahead={40 if lookahead is None else lookahead}" in options  # medium's own: 40
