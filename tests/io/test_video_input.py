"""Video files as T0, T1 or W: decoding, frame numbering, seeking and bad input."""

import os

import numpy as np
import pytest
from typer.testing import CliRunner

from bary_comp.cli.app import render_app
from bary_comp.cli.tools import tools_app
from bary_comp.io.video_probe import read_video_props
from bary_comp.io.video_read import VideoDecoder
from tests.imagefiles import read_file, srgb_decode, write_sequence
from tests.videofiles import decoded_planes, reference_rgb, write_video

runner = CliRunner()

# (file, encoder, pixel format, matrix tag, full-range tag, options); None: the tag is left out.
CASES = [
    ("h264_709.mp4", "libx264", "yuv420p", "bt709", False, {}),
    ("h264_untagged.mp4", "libx264", "yuv420p", None, None, {}),
    ("h264_601_full.mp4", "libx264", "yuv420p", "bt601", True, {}),
    ("hevc_709_10bit.mp4", "libx265", "yuv420p10le", "bt709", False, {"x265-params": "log-level=error"}),
    ("prores_709.mov", "prores_ks", "yuv422p10le", "bt709", False, {}),
    ("prores4444_alpha.mov", "prores_ks", "yuva444p10le", "bt709", False, {"profile": "4"}),
    ("vp9_601.webm", "libvpx-vp9", "yuv420p", "bt601", False, {}),
    ("vp9_709_full.webm", "libvpx-vp9", "yuv444p", "bt709", True, {}),
    ("ffv1_untagged.mkv", "ffv1", "yuv444p", None, None, {}),
    ("ffv1_601_full.mkv", "ffv1", "yuv420p", "bt601", True, {}),
    ("ffv1_rgb.mkv", "ffv1", "bgr0", None, None, {}),
    ("ffv1_rgb_10bit.mkv", "ffv1", "gbrp10le", None, None, {}),
    ("ffv1_grey.mkv", "ffv1", "gray", None, None, {}),
    ("h264_709_10bit.mkv", "libx264", "yuv420p10le", "bt709", False, {}),
]


def _expected_decode(matrix, full_range):
    """What an untagged stream is taken as: BT.601, limited (FFmpeg's conventions)."""
    return matrix or "bt601", bool(full_range)


@pytest.mark.parametrize("name,encoder,pix_fmt,matrix,full_range,options", CASES, ids=[c[0] for c in CASES])
def test_decode_matches_numpy(tmp_path, name, encoder, pix_fmt, matrix, full_range, options):
    path = write_video(tmp_path / name, encoder, pix_fmt, matrix=matrix, full_range=full_range, options=options)
    props = read_video_props(str(path), max_pixels=10**8)
    assert (props.width, props.height, props.frame_count, props.fps) == (64, 48, 12, 24.0)
    want_matrix, want_full = _expected_decode(matrix, full_range)
    if not pix_fmt.startswith(("bgr", "gbr", "gray")):
        assert (props.matrix, props.full_range) == (want_matrix, want_full)
    decoded = decoded_planes(path)
    assert len(decoded) == 12
    decoder = VideoDecoder(props)
    channels = len(props.parts[0].channels)
    for i in (0, 5, 11):
        got = decoder.read(i, channels)
        assert got.dtype == np.float32 and got.shape == (48, 64, channels)
        want = reference_rgb(decoded[i], want_matrix, want_full)
        np.testing.assert_allclose(got, want, atol=2e-6)
    decoder.close()


@pytest.mark.parametrize(
    "trc,space",
    [
        (1, "sRGB Encoded Rec.709 (sRGB)"),
        (13, "sRGB Encoded Rec.709 (sRGB)"),
        (None, "sRGB Encoded Rec.709 (sRGB)"),
        (8, "Linear Rec.709 (sRGB)"),
    ],
)
def test_transfer_decides_the_colour_space(tmp_path, trc, space):
    """BT.709, sRGB and untagged transfers take the display-referred path; linear is scene-linear."""
    path = write_video(tmp_path / "v.mkv", "ffv1", "yuv444p", matrix=None, full_range=None, frames=2, trc=trc)
    result = runner.invoke(tools_app, ["inspect", str(path), str(path), str(path), "--json"])
    import json

    found = json.loads(result.output)["inputs"]["T1"]
    assert found["colour_space"]["name"] == space
    assert found["colour_space"]["reason"].startswith("video transfer ")
    assert ("(untagged" in found["colour_space"]["reason"]) == (trc is None)


@pytest.mark.parametrize("pix_fmt", ["yuv420p", "yuv422p10le"])
def test_odd_sizes_repeat_the_last_chroma_sample(tmp_path, pix_fmt):
    path = write_video(tmp_path / "odd.mkv", "ffv1", pix_fmt, size=(63, 47), frames=2)
    props = read_video_props(str(path), max_pixels=10**8)
    got = VideoDecoder(props).read(1, 3)
    assert got.shape == (47, 63, 3)
    np.testing.assert_allclose(got, reference_rgb(decoded_planes(path)[1], "bt709", False), atol=2e-6)


def test_codes_decode_as_stored(tmp_path):
    """Lossless FFV1: the planes decoded are the planes written, so the RGB follows from codes."""
    path = write_video(tmp_path / "v.mkv", "ffv1", "yuv444p", matrix="bt709", full_range=False, frames=2, seed=3)
    props = read_video_props(str(path), max_pixels=10**8)
    got = VideoDecoder(props).read(1, 3)
    y, cb, cr = (p for p in decoded_planes(path)[1][0])
    # BT.709 limited range, written out: R = Y' + 1.5748 Cr', B = Y' + 1.8556 Cb'.
    yn, cbn, crn = (y - 16) / 219, (cb - 128) / 224, (cr - 128) / 224
    r = yn + 1.5748 * crn
    b = yn + 1.8556 * cbn
    g = (yn - 0.2126 * r - 0.0722 * b) / 0.7152
    np.testing.assert_allclose(got, np.clip(np.stack([r, g, b], axis=2), 0, 1), atol=2e-6)


GOPS = [
    ("gop.mp4", "libx264", {"x264-params": "keyint=4:min-keyint=4:bframes=2:scenecut=0"}),
    # x265's open GOPs: the pictures before a CRA in display order need the GOP before it.
    (
        "gop_hevc.mp4",
        "libx265",
        {"x265-params": "log-level=error:keyint=4:min-keyint=4:bframes=3:open-gop=1:scenecut=0"},
    ),
    ("gop_vp9.webm", "libvpx-vp9", {"g": "4", "auto-alt-ref": "1", "lag-in-frames": "8"}),
]


@pytest.mark.cpu_levels
@pytest.mark.parametrize("name,encoder,options", GOPS, ids=[g[0] for g in GOPS])
def test_any_order_gives_the_same_frames(tmp_path, name, encoder, options):
    """Seeking is frame-exact: frames read in any order equal frames read in order."""
    path = write_video(tmp_path / name, encoder, "yuv420p", options=options)
    props = read_video_props(str(path), max_pixels=10**8)
    assert len(props.key_frames) >= 3
    in_order = [VideoDecoder(props).read(i, 3) for i in range(12)]
    decoder = VideoDecoder(props, cache_frames=2)
    for i in (9, 2, 11, 0, 7, 6, 3, 10, 1, 8, 5, 4):
        assert np.array_equal(decoder.read(i, 3), in_order[i]), i
    sequential = VideoDecoder(props)
    assert all(np.array_equal(sequential.read(i, 3), in_order[i]) for i in range(12))


def _pngs(root, label, frames, seed, first=1001):
    rng = np.random.default_rng(seed)
    pixels = {f: rng.integers(0, 256, (48, 64, 3), dtype=np.uint8) for f in range(first, first + frames)}
    write_sequence(root / label, label.lower(), pixels)
    return pixels


def test_prores_t1_with_png_sequences(tmp_path):
    """A whole render: ProRes T1 (BT.709, limited), PNG T0 and W, EXR out, against numpy."""
    t1 = write_video(tmp_path / "t1.mov", "prores_ks", "yuv422p10le")
    t0 = _pngs(tmp_path, "T0", 12, 1)
    w = _pngs(tmp_path, "W", 12, 2)
    result = runner.invoke(
        render_app,
        [
            str(tmp_path / "T0"),
            str(t1),
            str(tmp_path / "W"),
            "-o",
            str(tmp_path / "out" / "c.####.exr"),
            "--exr-type",
            "float",
            "-q",
        ],
    )
    assert result.exit_code == 0, result.output
    decoded = decoded_planes(t1)
    for f in (1001, 1006, 1012):
        t1_rgb = srgb_decode(reference_rgb(decoded[f - 1001], "bt709", False))
        t0_rgb, w_rgb = srgb_decode(t0[f] / 255), srgb_decode(w[f] / 255)
        want = t0_rgb + w_rgb * (t1_rgb - t0_rgb)
        np.testing.assert_allclose(read_file(tmp_path / "out" / f"c.{f}.exr"), want, atol=1e-4)


def test_video_start_and_fps_default(tmp_path):
    t1 = write_video(tmp_path / "t1.mov", "prores_ks", "yuv422p10le", frames=6, rate=25)
    _pngs(tmp_path, "T0", 4, 1, first=11)
    _pngs(tmp_path, "W", 4, 2, first=11)
    args = [str(tmp_path / "T0"), str(t1), str(tmp_path / "W")]
    report = runner.invoke(tools_app, ["inspect", *args, "--json"])
    import json

    data = json.loads(report.output)
    assert data["inputs"]["T1"]["frames"] == "11-16" and data["render"]["fps"] == 25.0
    assert data["inputs"]["T1"]["file"]["video"]["colour_tags"][0] == "matrix bt709 (tagged)"
    # With --video-start 13 the video covers 13-18 and lacks 11-12.
    late = runner.invoke(tools_app, ["inspect", *args, "--video-start", "13"])
    assert late.exit_code == 2 and "lacks frames 11-12" in late.output


def test_too_few_frames_follow_missing(tmp_path):
    t1 = write_video(tmp_path / "t1.mkv", "ffv1", "bgr0", frames=3, matrix=None, full_range=None)
    _pngs(tmp_path, "T0", 5, 1)
    w = _pngs(tmp_path, "W", 5, 2)
    for f in w:
        w[f][:] = 255  # the composite is T1
    write_sequence(tmp_path / "W", "w", w)
    args = [str(tmp_path / "T0"), str(t1), str(tmp_path / "W")]
    stopped = runner.invoke(render_app, [*args, "-o", str(tmp_path / "a" / "c.####.png")])
    assert stopped.exit_code == 2 and "lacks frames 1004-1005" in stopped.output
    assert not (tmp_path / "a").exists()
    held = runner.invoke(render_app, [*args, "-o", str(tmp_path / "b" / "c.####.png"), "--missing", "hold", "-q"])
    assert held.exit_code == 0, held.output
    last = np.rint(reference_rgb(decoded_planes(t1)[2], None, True) * 255)
    for f in (1003, 1004, 1005):
        assert np.array_equal(read_file(tmp_path / "b" / f"c.{f}.png"), last)


@pytest.mark.cpu_levels
def test_chunks_are_byte_identical_to_one_run(tmp_path):
    """Farm chunks with a temporal W filter on an H.264 W (B-frames, key frames every 4)."""
    _pngs(tmp_path, "T0", 12, 1)
    t1 = write_video(tmp_path / "t1.mkv", "ffv1", "yuv420p", seed=4)
    w = write_video(
        tmp_path / "w.mp4",
        "libx264",
        "yuv420p",
        seed=5,
        options={"x264-params": "keyint=4:min-keyint=4:bframes=2:scenecut=0"},
    )
    args = [str(tmp_path / "T0"), str(t1), str(w), "-w", "temporal=radius_frames=2", "-q"]
    # Four workers ask the decoders for frames out of order; the chunks decode from seeks.
    whole = runner.invoke(render_app, [*args, "-o", str(tmp_path / "one" / "c.####.png"), "-j", "4"])
    assert whole.exit_code == 0, whole.output
    for chunk in ("1006-1009", "1001-1005", "1010-1012"):
        result = runner.invoke(
            render_app, [*args, "-o", str(tmp_path / "farm" / "c.####.png"), "--frames", chunk, "-j", "1"]
        )
        assert result.exit_code == 0, result.output
    names = sorted(os.listdir(tmp_path / "one"))
    assert len(names) == 12 and names == sorted(os.listdir(tmp_path / "farm"))
    for name in names:
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "farm" / name).read_bytes(), name


def test_decoder_keeps_few_frames(tmp_path):
    """Memory stays flat: a decoder keeps at most its cache of frames, however many it reads."""
    path = write_video(tmp_path / "v.mp4", "libx264", "yuv420p", frames=30)
    decoder = VideoDecoder(read_video_props(str(path), max_pixels=10**8), cache_frames=3)
    for i in range(30):
        decoder.read(i, 3)
        assert len(decoder._cache) <= 3


def test_black_and_hold_outside_the_video(tmp_path):
    t1 = write_video(tmp_path / "t1.mkv", "ffv1", "bgr0", frames=2, matrix=None, full_range=None)
    _pngs(tmp_path, "T0", 4, 1)
    w = {f: np.full((48, 64, 3), 255, np.uint8) for f in range(1001, 1005)}
    write_sequence(tmp_path / "W", "w", w)
    args = [str(tmp_path / "T0"), str(t1), str(tmp_path / "W"), "-q"]
    result = runner.invoke(
        render_app, [*args, "-o", str(tmp_path / "b" / "c.####.png"), "--missing", "black", "--video-start", "1002"]
    )
    assert result.exit_code == 0, result.output
    frames = [np.rint(reference_rgb(d, None, True) * 255) for d in decoded_planes(t1)]
    got = {f: read_file(tmp_path / "b" / f"c.{f}.png") for f in range(1001, 1005)}
    assert not got[1001].any() and not got[1004].any()
    assert np.array_equal(got[1002], frames[0]) and np.array_equal(got[1003], frames[1])
    result = runner.invoke(
        render_app, [*args, "-o", str(tmp_path / "h" / "c.####.png"), "--missing", "hold", "--video-start", "1002"]
    )
    assert result.exit_code == 0, result.output
    assert np.array_equal(read_file(tmp_path / "h" / "c.1001.png"), frames[0])
    assert np.array_equal(read_file(tmp_path / "h" / "c.1004.png"), frames[1])


def test_damaged_frame_stops_the_render(tmp_path):
    """A frame whose data is damaged (found only when it is decoded): exit 1, the file and the
    frame named, no video left behind."""
    import av

    _pngs(tmp_path, "T0", 12, 1)
    _pngs(tmp_path, "W", 12, 2)
    v = write_video(tmp_path / "t1.mov", "prores_ks", "yuv422p10le")
    with av.open(str(v)) as c:
        where = [p.pos for p in c.demux(video=0) if p.size][5]
    data = bytearray(v.read_bytes())
    data[where : where + 24] = b"\xff" * 24  # frame 6's header
    v.write_bytes(bytes(data))
    out = tmp_path / "out.mp4"
    result = runner.invoke(render_app, [str(tmp_path / "T0"), str(v), str(tmp_path / "W"), "-o", str(out)])
    assert result.exit_code == 1, result.output
    assert f"{v}, frame 1006: cannot decode frame 6 of the video" in result.output
    assert "Traceback" not in result.output and not out.exists()
    assert sorted(os.listdir(tmp_path)) == ["T0", "W", "t1.mov"]


def test_variable_rate_needs_a_fixed_rate(tmp_path):
    pts = [0, 40, 100, 130, 200, 240]
    v = write_video(tmp_path / "vfr.mkv", "ffv1", "yuv444p", frames=6, pts=pts)
    still = tmp_path / "still.png"
    _pngs(tmp_path, "S", 1, 1)
    os.replace(tmp_path / "S" / "s.1001.png", still)
    args = [str(still), str(v), str(still), "-o", str(tmp_path / "out.mp4")]
    refused = runner.invoke(render_app, args)
    assert refused.exit_code == 2 and "variable frame rate" in refused.output and "--video-fps" in refused.output
    fixed = runner.invoke(render_app, [*args, "--video-fps", "25", "-q"])
    assert fixed.exit_code == 0, fixed.output
    import av

    with av.open(str(tmp_path / "out.mp4")) as c:
        assert c.streams.video[0].average_rate == 25 and c.streams.video[0].frames == 6


@pytest.mark.parametrize(
    "damage", ["truncated_mp4", "truncated_mkv", "truncated_index", "garbage", "size", "no_video", "pq"]
)
def test_bad_videos_fail_before_frame_one(tmp_path, damage):
    _pngs(tmp_path, "T0", 12, 1)
    _pngs(tmp_path, "W", 12, 2)
    if damage in ("truncated_mp4", "truncated_mkv"):
        if damage == "truncated_mkv":
            v = write_video(tmp_path / "t1.mkv", "ffv1", "yuv444p")
        else:
            # The frame index (moov) first, as "faststart" writes it: the cut keeps it.
            v = write_video(
                tmp_path / "t1.mov", "prores_ks", "yuv422p10le", container_options={"movflags": "faststart"}
            )
        data = v.read_bytes()
        v.write_bytes(data[: len(data) * 6 // 10])
        expect = "T1: the video is truncated or damaged: its header says "
    elif damage == "truncated_index":
        v = write_video(tmp_path / "t1.mp4", "libx264", "yuv420p")
        v.write_bytes(v.read_bytes()[:-200])  # the frame index (moov) is at the end: cut
        expect = "T1: the video holds no frame that can be read (a truncated or damaged file?)"
    elif damage == "garbage":
        v = tmp_path / "t1.mov"
        v.write_bytes(os.urandom(5000))
        expect = "not a readable video"
    elif damage == "size":
        v = write_video(tmp_path / "t1.mov", "prores_ks", "yuv422p10le", size=(80, 48))
        expect = "differ in resolution"
    elif damage == "no_video":
        import av

        v = tmp_path / "t1.mkv"
        with av.open(str(v), "w") as c:
            s = c.add_stream("pcm_s16le", rate=8000, layout="mono")
            frame = av.AudioFrame.from_ndarray(np.zeros((1, 800), np.int16), format="s16", layout="mono")
            frame.sample_rate, frame.pts = 8000, 0
            for p in s.encode(frame):
                c.mux(p)
            for p in s.encode(None):
                c.mux(p)
        expect = "no video stream"
    else:
        v = write_video(tmp_path / "t1.mkv", "ffv1", "yuv444p", trc=16)
        expect = "transfer smpte2084 (PQ) is not supported; give its colour space with --t1-colorspace"
    out = tmp_path / "out.mp4"
    result = runner.invoke(render_app, [str(tmp_path / "T0"), str(v), str(tmp_path / "W"), "-o", str(out)])
    assert result.exit_code == 2, result.output
    assert expect in result.output and str(v) in result.output
    assert "Traceback" not in result.output
    assert not [n for n in os.listdir(tmp_path) if "out" in n]  # no output, no temporary file
    report = runner.invoke(tools_app, ["inspect", str(tmp_path / "T0"), str(v), str(tmp_path / "W")])
    assert report.exit_code == 2 and report.output.count(expect) == 1, report.output


def test_preview_and_tune_take_the_video_options(tmp_path):
    from bary_comp.cli.tools import _render_args
    from bary_comp.pipeline.options import RenderOptions

    t1 = write_video(tmp_path / "t1.mov", "prores_ks", "yuv422p10le", frames=4)
    _pngs(tmp_path, "W", 4, 2, first=1)
    args = [str(t1), str(t1), str(tmp_path / "W"), "-o", str(tmp_path / "sheet.png")]
    assert runner.invoke(tools_app, ["preview", *args, "--frame", "4", "--video-start", "1"]).exit_code == 0
    late = runner.invoke(tools_app, ["preview", *args, "--frame", "4", "--video-start", "5", "--overwrite"])
    assert late.exit_code == 2 and "lacks frames 4" in late.output
    # The tuner's command line carries them over to the render.
    assert _render_args(RenderOptions(video_start=3, video_fps=25.0)) == ["--video-start", "3", "--video-fps", "25.0"]
