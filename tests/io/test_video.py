"""Video outputs, checked by decoding them."""

import numpy as np
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from bary_comp.io.video_write import CODECS, encoded_size, to_planes
from tests.imagefiles import read_file, srgb_decode, srgb_encode, write_sequence

runner = CliRunner()


def smooth_inputs(root, n=6, size=(48, 64)):
    h, w = size
    y, x = np.mgrid[0:h, 0:w] / max(h, w)
    frames = {}
    for label, phase in (("T0", 0.0), ("T1", 1.0), ("W", 2.0)):
        seq = {}
        for f in range(1, n + 1):
            rgb = np.stack(
                [
                    0.5 + 0.4 * np.sin(6 * x + phase + f * 0.2),
                    0.5 + 0.4 * np.cos(5 * y + phase),
                    0.5 + 0.3 * np.sin(4 * (x + y) + f * 0.1),
                ],
                axis=2,
            )
            seq[f] = np.rint(rgb * 255).astype(np.uint8)
        write_sequence(root / label, label.lower(), seq)
        frames[label] = seq
    return frames


def reference(frames, f):
    t0, t1, w = (srgb_decode(frames[k][f] / 255) for k in ("T0", "T1", "W"))
    return np.rint(np.clip(srgb_encode(t0 + w * (t1 - t0)), 0, 1) * 255)


def decode(path):
    import av

    with av.open(str(path)) as c:
        s = c.streams.video[0]
        cc = s.codec_context
        info = dict(
            rate=s.average_rate,
            pix_fmt=cc.pix_fmt,
            primaries=cc.color_primaries,
            trc=cc.color_trc,
            space=cc.colorspace,
            range=cc.color_range,
            width=s.width,
            height=s.height,
        )
        frames = []
        matrix = {"dst_colorspace": "ITU709"} if cc.colorspace == 1 else {}
        for fr in c.decode(video=0):
            frames.append(fr.to_ndarray(format="rgb24", **matrix))
    return frames, info


def psnr(frames, refs):
    mse = np.mean([np.mean((a.astype(float) - b) ** 2) for a, b in zip(frames, refs)])
    return 10 * np.log10(255**2 / max(mse, 1e-12))


def ffmpeg_reference_psnr(refs, tmp_path):
    """What FFmpeg's own conversion (swscale) and libx264 reach on the reference frames."""
    import av

    path = str(tmp_path / "ref.mp4")
    with av.open(path, "w") as c:
        s = c.add_stream("libx264", rate=24, options={"crf": "18", "preset": "medium"})
        s.width, s.height, s.pix_fmt = refs[0].shape[1], refs[0].shape[0], "yuv420p"
        s.codec_context.colorspace = 1
        for i, ref in enumerate(refs):
            fr = av.VideoFrame.from_ndarray(ref.astype(np.uint8), format="rgb24")
            fr = fr.reformat(format="yuv420p", dst_colorspace="ITU709")
            fr.pts = i
            for p in s.encode(fr):
                c.mux(p)
        for p in s.encode(None):
            c.mux(p)
    frames, _ = decode(path)
    return psnr(frames, refs)


def test_mp4_plays_with_right_count_rate_format_tags_and_quality(tmp_path):
    frames = smooth_inputs(tmp_path)
    out = tmp_path / "c.mp4"
    r = runner.invoke(
        render_app, [str(tmp_path / "T0"), str(tmp_path / "T1"), str(tmp_path / "W"), "-o", str(out), "--fps", "25"]
    )
    assert r.exit_code == 0, r.output
    decoded, info = decode(out)
    assert len(decoded) == 6
    assert info["rate"] == 25 and info["pix_fmt"] == "yuv420p"
    assert (info["primaries"], info["trc"], info["space"], info["range"]) == (1, 13, 1, 1)
    refs = [reference(frames, f) for f in range(1, 7)]
    ours = psnr(decoded, refs)
    assert ours > 35
    assert ours >= ffmpeg_reference_psnr(refs, tmp_path) - 1.0


def test_ffv1_is_lossless_against_png(tmp_path):
    smooth_inputs(tmp_path, n=2)
    base = [str(tmp_path / "T0"), str(tmp_path / "T1"), str(tmp_path / "W")]
    assert runner.invoke(render_app, base + ["-o", str(tmp_path / "c.mkv")]).exit_code == 0
    assert runner.invoke(render_app, base + ["-o", str(tmp_path / "p" / "c.####.png")]).exit_code == 0
    decoded, info = decode(tmp_path / "c.mkv")
    assert info["space"] == 0 and info["range"] == 2
    for i, f in enumerate((1, 2)):
        np.testing.assert_array_equal(decoded[i], read_file(tmp_path / "p" / f"c.{f:04d}.png"))


def test_odd_size_is_padded_to_even(tmp_path):
    smooth_inputs(tmp_path, n=2, size=(33, 47))
    r = runner.invoke(
        render_app, [str(tmp_path / "T0"), str(tmp_path / "T1"), str(tmp_path / "W"), "-o", str(tmp_path / "o.mp4")]
    )
    assert r.exit_code == 0, r.output
    decoded, info = decode(tmp_path / "o.mp4")
    assert (info["width"], info["height"]) == (48, 34)
    assert encoded_size(47, 33, CODECS["prores"]) == (48, 33)


def test_codec_must_fit_the_container(tmp_path):
    smooth_inputs(tmp_path, n=1)
    r = runner.invoke(
        render_app,
        [
            str(tmp_path / "T0"),
            str(tmp_path / "T1"),
            str(tmp_path / "W"),
            "-o",
            str(tmp_path / "o.webm"),
            "--codec",
            "h264",
        ],
    )
    assert r.exit_code == 2 and "webm" in r.output
    assert not (tmp_path / "o.webm").exists()


def test_planes_follow_bt709_limited_range():
    rgb = np.zeros((2, 2, 3), np.float32)
    rgb[...] = (1.0, 1.0, 1.0)
    y, cb, cr = to_planes(rgb, None, "yuv420p")
    assert y.max() == 235 and cb[0, 0] == 128 and cr[0, 0] == 128
    rgb[...] = (1.0, 0.0, 0.0)
    y, cb, cr = to_planes(rgb, None, "yuv420p")
    assert y[0, 0] == round(16 + 219 * 0.2126) and cr[0, 0] == 240
    y10, _, _ = to_planes(np.ones((2, 2, 3), np.float32), None, "yuv422p10le")
    assert y10.max() == 940


def test_planes_handle_nan_and_inf():
    rgb = np.array([[[np.nan, np.inf, -np.inf], [0.5, 0.5, 0.5]]], np.float32).repeat(2, axis=0)
    for plane in to_planes(rgb, None, "yuv420p"):
        assert plane.dtype == np.uint8


def test_code_path_matches_float_path():
    from bary_comp.io.video_write import planes_from_codes

    rng = np.random.default_rng(4)
    rgb = rng.random((8, 10, 3)).astype(np.float32)
    codes = np.rint(rgb * 255).astype(np.uint8)
    fast = planes_from_codes(codes, None, "yuv420p")
    slow = to_planes(codes.astype(np.float32) / 255, None, "yuv420p")
    for a, b in zip(fast, slow):
        assert a.shape == b.shape
        assert np.abs(a.astype(int) - b.astype(int)).max() <= 1
    packed = planes_from_codes(codes, None, "bgr0")[0].reshape(8, 10, 4)
    np.testing.assert_array_equal(packed[..., 2], codes[..., 0])


def test_alpha_goes_to_video_only_where_the_codec_stores_it():
    assert CODECS["h264"].pixel_format(True) == "yuv420p" and not CODECS["h264"].keeps_alpha(True)
    assert CODECS["prores4444"].pixel_format(True) == "yuva444p10le" and CODECS["prores4444"].keeps_alpha(True)
    assert CODECS["prores4444"].pixel_format(False) == "yuv444p10le" and not CODECS["prores4444"].keeps_alpha(False)
    assert CODECS["ffv1"].pixel_format(True) == "bgra"
