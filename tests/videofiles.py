"""Test videos written with PyAV directly, and an independent decode of their pixels.

Videos are made from Y'CbCr planes of random codes (so every matrix and range is exercised) and
tagged on the stream and the frames as a camera or an editing tool would. The reference decode
reads the planes PyAV decodes and converts them with the inverse of the R'G'B' -> Y'PbPr matrix
(numpy's ``inv``, not bary-comp's formula), the range scaled as H.273 writes it.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np

KR_KB = {"bt709": (0.2126, 0.0722), "bt601": (0.299, 0.114)}
TAGS = {
    "bt709": dict(colorspace=1, color_primaries=1, color_trc=1),
    "bt601": dict(colorspace=6, color_primaries=6, color_trc=6),
}


def write_video(
    path,
    encoder: str,
    pix_fmt: str,
    *,
    frames: int = 12,
    size=(64, 48),
    matrix: str | None = "bt709",
    full_range: bool | None = False,
    options: dict | None = None,
    rate: int = 24,
    pts=None,
    seed: int = 0,
    trc: int | None = None,
    container_options: dict | None = None,
):
    """A video of ``frames`` random-code frames; ``matrix``/``full_range`` None leaves a tag out.
    ``pts`` gives each frame's timestamp in milliseconds (a variable rate)."""
    import av

    width, height = size
    rng = np.random.default_rng(seed)
    tags = dict(TAGS[matrix]) if matrix else {}
    if full_range is not None:
        tags["color_range"] = 2 if full_range else 1
    if trc is not None:
        tags["color_trc"] = trc
    with av.open(str(path), "w", options=container_options or {}) as container:
        stream = container.add_stream(encoder, rate=rate, options=options or {})
        stream.width, stream.height, stream.pix_fmt = width, height, pix_fmt
        if pts is not None:
            stream.time_base = Fraction(1, 1000)
        for key, value in tags.items():
            setattr(stream.codec_context, key, value)
        for i in range(frames):
            frame = av.VideoFrame(width, height, pix_fmt)
            fmt = frame.format
            for plane, comp in zip(frame.planes, sorted(fmt.components, key=lambda c: c.plane)):
                bits = comp.bits
                dtype = np.dtype("<u2") if bits > 8 else np.dtype(np.uint8)
                view = np.frombuffer(plane, dtype=dtype).reshape(plane.height, plane.line_size // dtype.itemsize)
                lo, hi = (0, 2**bits - 1)
                if not fmt.is_rgb and not comp.is_alpha and not full_range:
                    scale = 2 ** (bits - 8)
                    lo, hi = 16 * scale, (235 if comp.plane == 0 else 240) * scale
                packed = len(frame.planes) == 1 and len(fmt.components) > 1
                samples = plane.width * (4 if packed else 1)  # packed: bgr0's four bytes
                view[:, :samples] = rng.integers(lo, hi + 1, (plane.height, samples))
            for key, value in tags.items():
                setattr(frame, key, value)
            if pts is not None:
                frame.pts, frame.time_base = pts[i], Fraction(1, 1000)
            else:
                frame.pts = i
            for packet in stream.encode(frame):
                container.mux(packet)
        for packet in stream.encode(None):
            container.mux(packet)
    return path


def decoded_planes(path) -> list[tuple[np.ndarray, ...]]:
    """Each frame's planes as PyAV decodes them, in order, at their own sizes."""
    import av

    out = []
    with av.open(str(path)) as container:
        for frame in container.decode(video=0):
            bits = max(c.bits for c in frame.format.components)
            dtype = np.dtype("<u2") if bits > 8 else np.dtype(np.uint8)
            planes = []
            for plane in frame.planes:
                rows = np.frombuffer(plane, dtype=dtype).reshape(plane.height, plane.line_size // dtype.itemsize)
                packed = len(frame.planes) == 1 and len(frame.format.components) > 1
                samples = plane.width * (4 if packed else 1)  # packed: bgr0's four bytes
                planes.append(rows[:, :samples].astype(np.float64))
            out.append((tuple(planes), bits, frame.format.name, frame.width, frame.height))
    return out


def reference_rgb(decoded, matrix: str | None, full_range: bool) -> np.ndarray:
    """RGB(A) float64 in [0, 1] of one decoded frame: chroma repeated, the inverse matrix."""
    planes, bits, fmt, width, height = decoded
    top = 2**bits - 1
    if fmt.startswith("gray"):  # Y' alone
        y = planes[0]
        return np.clip(y / top if full_range else (y / 2 ** (bits - 8) - 16) / 219, 0, 1)[:, :, None]
    if fmt == "bgr0":
        rgb = planes[0].reshape(height, width, 4)[:, :, [2, 1, 0]] / top
    elif fmt.startswith("gbr"):
        g, b, r = planes[:3]
        rgb = np.stack([r, g, b], axis=2) / top
    else:
        y, cb, cr = planes[:3]
        sy, sx = -(-height // cb.shape[0]), -(-width // cb.shape[1])  # 4:2:0 at 63x47: 32x24 chroma
        cb, cr = (np.repeat(np.repeat(c, sy, axis=0), sx, axis=1)[:height, :width] for c in (cb, cr))
        if full_range:
            ypbpr = np.stack([y / top, (cb - 2 ** (bits - 1)) / top, (cr - 2 ** (bits - 1)) / top], axis=2)
        else:
            s = 2 ** (bits - 8)
            ypbpr = np.stack([(y / s - 16) / 219, (cb / s - 128) / 224, (cr / s - 128) / 224], axis=2)
        kr, kb = KR_KB[matrix]
        kg = 1 - kr - kb
        to_ypbpr = np.array(
            [
                [kr, kg, kb],
                [-kr / (2 * (1 - kb)), -kg / (2 * (1 - kb)), 0.5],
                [0.5, -kg / (2 * (1 - kr)), -kb / (2 * (1 - kr))],
            ]
        )
        rgb = ypbpr @ np.linalg.inv(to_ypbpr).T
    if len(planes) > 3:
        rgb = np.concatenate([rgb, planes[3][:, :, None] / top], axis=2)
    return np.clip(rgb, 0, 1)
