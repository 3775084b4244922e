"""Every video codec decoded with PyAV and compared with the expected sRGB picture.

The expected picture is numpy's composite of the PNG inputs, sRGB-encoded. PyAV decodes the
frames; Y'CbCr goes back to RGB through numpy's BT.709 limited-range inverse. Lossy codecs are
held to a PSNR bound a little below what each reaches on these frames (measured figures beside
the bounds; 4:2:0 and 4:2:2 chroma on these saturated ramps is most of the loss) and to a mean
error near zero; FFV1 is lossless, at 8 and 16 bits, and its alpha too. ProRes 4444's alpha is
checked in its own plane.
"""

import numpy as np
import pytest

from tests.values_refs import blend, codes, render, smooth, srgb_decode, srgb_encode, write_png

SIZE = (48, 64)
FRAMES = (1, 2, 3, 4)


def _inputs(root, *, alpha=False):
    """Smooth 8-bit PNG sequences (changing a little each frame); returns the composite's
    expected sRGB values in [0, 1] (and alpha) per frame."""
    stored = {}
    for label, seed in (("T0", 0), ("T1", 10), ("W", 20)):
        channels = 4 if alpha and label != "W" else 3
        for f in FRAMES:
            samples = np.rint(smooth((*SIZE, channels), seed + f, low=0.1, high=0.9, noise=0.0) * 255).astype(np.uint8)
            write_png(root / label / f"x.{f:04d}.png", samples, color_type=6 if channels == 4 else 2)
            stored[label, f] = samples / 255.0
    expected = {}
    for f in FRAMES:
        t0, t1, w = stored["T0", f], stored["T1", f], srgb_decode(stored["W", f])
        colour = srgb_encode(blend(srgb_decode(t0[..., :3]), srgb_decode(t1[..., :3]), w))
        a = blend(t0[..., 3:], t1[..., 3:], w.mean(axis=2, keepdims=True)) if alpha else None
        expected[f] = (np.clip(colour, 0, 1), a)
    return expected


_KR, _KB = 0.2126, 0.0722  # BT.709


def _planes(frame) -> list[np.ndarray]:
    wide = frame.format.name.endswith(("10le", "12le", "16le"))
    dtype = np.uint16 if wide else np.uint8
    return [
        np.frombuffer(p, dtype).reshape(p.height, p.line_size // dtype().itemsize)[:, : p.width].astype(np.float64)
        for p in frame.planes
    ]


def _from_ycbcr(frame) -> np.ndarray:
    """RGB (and alpha) in [0, 1] of a Y'CbCr frame, by numpy: BT.709, limited range, chroma
    repeated over the pixels it covers. (FFmpeg's own conversion to RGB is not used: it shifts
    these frames by about two 8-bit codes on average.)"""
    bits = int(frame.format.name[-4:-2]) if frame.format.name.endswith("le") else 8
    scale = 2.0 ** (bits - 8)
    planes = _planes(frame)
    y = (planes[0] / scale - 16) / 219
    cb, cr = (np.repeat(np.repeat(p, y.shape[0] // p.shape[0], 0), y.shape[1] // p.shape[1], 1) for p in planes[1:3])
    cb, cr = (cb / scale - 128) / 224, (cr / scale - 128) / 224
    r = y + 2 * (1 - _KR) * cr
    b = y + 2 * (1 - _KB) * cb
    g = (y - _KR * r - _KB * b) / (1 - _KR - _KB)
    out = [r, g, b] + ([planes[3] / (2**bits - 1)] if len(planes) == 4 else [])
    return np.stack(out, axis=2)[: SIZE[0], : SIZE[1]]


def _decode(path):
    """Frames decoded by PyAV as values in [0, 1] (RGB codecs through FFmpeg's plain repacking to
    RGB, which only moves samples), and the stream's pixel format."""
    import av

    with av.open(str(path)) as container:
        stream = container.streams.video[0]
        frames = []
        for frame in container.decode(video=0):
            name = frame.format.name
            if name.startswith("yuv"):
                frames.append(_from_ycbcr(frame))
            else:
                wide = name.endswith("16le")
                fmt = ("rgba" if "a" in name[3:] else "rgb") + (
                    "64le" if wide and "a" in name[3:] else "48le" if wide else "" if "a" in name[3:] else "24"
                )
                frames.append(frame.to_ndarray(format=fmt) / (65535.0 if wide else 255.0))
        return frames, stream.codec_context.pix_fmt


def _psnr(decoded, expected):
    mse = np.mean([np.mean((d - e) ** 2) for d, e in zip(decoded, expected)])
    return 10 * np.log10(1.0 / max(mse, 1e-20))


def _run(root, name, *options):
    render(root / "T0", root / "T1", root / "W", "-o", root / name, *options)
    return root / name


# codec -> (output name, stream pixel format, PSNR bound in dB; measured on these frames)
LOSSY = {
    "h264": ("c.mp4", "yuv420p", 36.8),  # measured 37.36 dB
    "h265": ("c.mp4", "yuv420p", 37.6),  # 38.17
    "vp9": ("c.webm", "yuv420p", 38.3),  # 38.91
    "prores": ("c.mov", "yuv422p10le", 40.3),  # 40.86
    "prores4444": ("c.mov", "yuv444p12le", 60.0),  # 60.87; FFmpeg decodes ProRes 4444 as 12-bit
}
# A gain or offset (a wrong matrix or range) shifts the mean; coding noise does not (measured:
# at most 0.15 codes).
BIAS_CODES = 0.3


def _bias_codes(decoded, expected) -> np.ndarray:
    """Mean signed error per channel, in 8-bit codes."""
    return np.mean([d - e for d, e in zip(decoded, expected)], axis=(0, 1, 2)) * 255


@pytest.mark.parametrize("codec", list(LOSSY))
def test_lossy_codec_psnr(tmp_path, codec):
    expected = _inputs(tmp_path)
    name, pix_fmt, bound = LOSSY[codec]
    # Each container's default codec is taken without --codec.
    path = _run(tmp_path, name, *(["--codec", codec] if codec in ("h265", "prores4444") else []))
    decoded, stream_format = _decode(path)
    assert stream_format == pix_fmt and len(decoded) == len(FRAMES)
    want = [expected[f][0] for f in FRAMES]
    value = _psnr(decoded, want)
    assert value >= bound, value
    assert np.abs(_bias_codes(decoded, want)).max() <= BIAS_CODES


@pytest.mark.parametrize("bits", [8, 16])
def test_ffv1_is_exact(tmp_path, bits):
    expected = _inputs(tmp_path)
    path = _run(tmp_path, "c.mkv", "--bit-depth", bits)
    decoded, stream_format = _decode(path)
    assert stream_format == ("bgr0" if bits == 8 else "gbrp16le")
    for got, f in zip(decoded, FRAMES):
        got, want = np.rint(got * (2**bits - 1)), codes(expected[f][0], bits)
        assert np.abs(got - want).max() <= 1
        assert np.mean(got == want) > 0.99


@pytest.mark.parametrize("bits", [8, 16])
def test_ffv1_alpha_is_exact(tmp_path, bits):
    expected = _inputs(tmp_path, alpha=True)
    path = _run(tmp_path, "c.mkv", "--bit-depth", bits)
    decoded, stream_format = _decode(path)
    assert stream_format == ("bgra" if bits == 8 else "gbrap16le")
    for got, f in zip(decoded, FRAMES):
        got = np.rint(got * (2**bits - 1))
        colour, alpha = expected[f]
        assert np.abs(got[..., :3] - codes(colour, bits)).max() <= 1
        assert np.abs(got[..., 3:] - codes(alpha, bits)).max() <= 1
        assert np.mean(got[..., 3:] == codes(alpha, bits)) > 0.99


def test_prores4444_alpha(tmp_path):
    """ProRes 4444 stores alpha losslessly at 10 bits (FFmpeg decodes it at 12): within one
    10-bit step; the colour as in the test without alpha."""
    expected = _inputs(tmp_path, alpha=True)
    path = _run(tmp_path, "c.mov", "--codec", "prores4444")
    decoded, stream_format = _decode(path)
    assert stream_format == "yuva444p12le"
    got_alpha = np.stack([d[..., 3:] for d in decoded])
    want_alpha = np.stack([expected[f][1] for f in FRAMES])
    assert np.abs(got_alpha - want_alpha).max() <= 1.0 / 1023
    value = _psnr([d[..., :3] for d in decoded], [expected[f][0] for f in FRAMES])
    assert value >= LOSSY["prores4444"][2], value
