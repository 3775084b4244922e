"""Faults and interruptions on the real code paths: nothing is lost, nothing half-written,
and every failure explains itself with the file and the frame."""

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from bary_comp.errors import BaryCompError
from bary_comp.pipeline.options import RenderOptions
from bary_comp.pipeline.plan import make_plan
from bary_comp.pipeline.runner import run_plan
from tests.environment import unavailable
from tests.filters import references
from tests.imagefiles import read_file, write_sequence

SLOW_CHAIN = "blur=sigma_px=12"


def make_inputs(root, frames=range(1, 13), size=(96, 128), ext="png"):
    rng = np.random.default_rng(5)
    for label in ("T0", "T1", "W"):
        seq = {f: rng.integers(0, 256, size=(*size, 3)).astype(np.uint8) for f in frames}
        write_sequence(root / label, label.lower(), seq, ext=ext)
    return [str(root / "T0"), str(root / "T1"), str(root / "W")]


def cli(*args, **kw):
    return subprocess.Popen(
        [sys.executable, "-m", "bary_comp", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        **kw,
    )


def leftovers(folder):
    return [n for n in os.listdir(folder) if n.startswith(".bctmp-")]


def wait_for(condition, what, timeout=600):
    """Poll ``condition``; the timeout is only a safety net against a hung test."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if condition():
            return
        time.sleep(0.01)
    raise AssertionError(f"never saw {what}")


def wait_for_files(folder, count):
    wait_for(
        lambda: os.path.isdir(folder) and len([n for n in os.listdir(folder) if not n.startswith(".")]) >= count,
        f"{count} files in {folder}",
    )


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_signal_stops_quickly_and_leaves_valid_frames(tmp_path, signum):
    inputs = make_inputs(tmp_path, frames=range(1, 121), size=(160, 240))
    out = tmp_path / "out"
    jobs = 2
    proc = cli(*inputs, "-o", out / "c.####.png", "-w", SLOW_CHAIN, "-j", jobs)
    wait_for_files(out, 2)
    proc.send_signal(signum)
    # Frames are renamed into place when complete: what is there now was done by the signal.
    done_at_signal = len([n for n in os.listdir(out) if not n.startswith(".")])
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 128 + signum, err
    assert "stopped after" in err and "Traceback" not in err
    done = sorted(os.listdir(out))
    # "Stops after the frames in flight": at most the 2 * jobs frames queued ahead (of which
    # jobs were running) complete after the signal; the rest of the 120 never start.
    assert done_at_signal <= len(done) <= done_at_signal + 2 * jobs, (done_at_signal, len(done))
    assert not leftovers(out)
    for name in done:
        assert read_file(out / name).shape == (160, 240, 3)


def test_signal_during_video_removes_it(tmp_path):
    inputs = make_inputs(tmp_path, frames=range(1, 121), size=(160, 240))
    proc = cli(*inputs, "-o", tmp_path / "v.mp4", "-w", SLOW_CHAIN, "-j", "2")
    # The video is encoded into a hidden temporary file from the first frame on: signal once
    # that exists, so that a fast machine cannot finish all 120 frames before the signal.
    wait_for(lambda: leftovers(tmp_path), "the temporary video")
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 130, err
    assert not (tmp_path / "v.mp4").exists() and not leftovers(tmp_path)


@pytest.mark.cpu_levels
def test_kill_9_then_resume_equals_an_uninterrupted_run(tmp_path):
    inputs = make_inputs(tmp_path, frames=range(1, 61), size=(120, 160))
    chain = SLOW_CHAIN + ",dither=method=bayer:levels=3,grain=strength=0.3:seed=4"
    ref = tmp_path / "ref"
    subprocess.run(
        [sys.executable, "-m", "bary_comp", *inputs, "-o", str(ref / "c.####.png"), "-w", chain, "-q"], check=True
    )
    out = tmp_path / "out"
    proc = cli(*inputs, "-o", out / "c.####.png", "-w", chain, "-j", "2")
    wait_for_files(out, 5)
    proc.kill()
    proc.communicate()
    partial = len(os.listdir(out))
    result = subprocess.run(
        [sys.executable, "-m", "bary_comp", *inputs, "-o", str(out / "c.####.png"), "-w", chain, "--resume", "-q"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, result.stderr
    assert not leftovers(out)
    names = sorted(os.listdir(ref))
    assert sorted(os.listdir(out)) == names and partial < len(names) + 1
    for name in names:
        assert (ref / name).read_bytes() == (out / name).read_bytes(), name
    # The anchor: resumed frames on both sides of the kill also equal numpy's chain and blend.
    for f in (1, min(partial + 1, 60), 60):
        want = reference_frame(
            tmp_path, f, [lambda w: references.gaussian_blur(w, 12.0, 120), bayer(3), grain(0.3, 1.5, 4, f)]
        )
        got = read_file(out / f"c.{f:04d}.png").astype(np.float64)
        assert np.abs(got - np.clip(references.srgb_encode(want), 0, 1) * 255).max() <= 0.5 + 1e-3, f


def reference_frame(root, frame, chain):
    """numpy's composite of ``frame`` of make_inputs' PNG sequences with ``chain`` (functions
    of linear W) applied in order, W clamped to [0, 1]; linear light."""
    stored = {k: references.png_values(root / k / f"{k.lower()}.{frame:04d}.png") for k in ("T0", "T1", "W")}
    w = stored["W"]
    for step in chain:
        w = step(w)
    return references.blend(stored["T0"], stored["T1"], w)


def bayer(levels):
    def run(w):
        v = np.clip(references.srgb_encode(w), 0, 1)
        return references.srgb_decode(references.ordered_dither(v, levels, references.bayer_thresholds(*v.shape[:2])))

    return run


def grain(strength, scale_px, seed, frame):
    def run(w):
        g = references.grain_texture(*w.shape[:2], scale_px, seed, frame)
        return references.srgb_decode(references.srgb_encode(w) * (1 + strength * g))

    return run


@pytest.fixture
def small_disk(tmp_path):
    mount = tmp_path / "disk"
    mount.mkdir()
    if os.geteuid() != 0 or subprocess.run(["mount", "-t", "tmpfs", "-o", "size=400k", "tmpfs", str(mount)]).returncode:
        unavailable("needs root to mount a small tmpfs")
    yield mount
    subprocess.run(["umount", str(mount)])


def test_disk_full_keeps_completed_frames_valid(tmp_path, small_disk):
    inputs = make_inputs(tmp_path, frames=range(1, 31), size=(128, 128))
    proc = cli(*inputs, "-o", small_disk / "c.####.png", "--png-compression", "0")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 1, err
    assert "c.0" in err and "frame" in err and "Traceback" not in err
    assert not leftovers(small_disk)
    names = sorted(os.listdir(small_disk))
    assert 0 < len(names) < 30
    for name in names:
        assert read_file(small_disk / name).shape == (128, 128, 3)


def test_disk_full_video_is_removed(tmp_path, small_disk):
    inputs = make_inputs(tmp_path, frames=range(1, 41), size=(128, 128))
    proc = cli(*inputs, "-o", small_disk / "c.mkv")
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 1, err
    assert os.listdir(small_disk) == []


def test_read_only_output(tmp_path):
    inputs = make_inputs(tmp_path, frames=range(1, 3))
    ro = tmp_path / "ro"
    ro.mkdir()
    if os.geteuid() == 0:
        if subprocess.run(["mount", "-t", "tmpfs", "-o", "ro,size=64k", "tmpfs", str(ro)]).returncode:
            unavailable("cannot mount a read-only tmpfs")
    else:
        ro.chmod(0o555)
    try:
        proc = cli(*inputs, "-o", ro / "c.####.png")
        _, err = proc.communicate(timeout=600)
        assert proc.returncode == 1, err
        assert str(ro) in err and "Traceback" not in err
    finally:
        if os.geteuid() == 0:
            subprocess.run(["umount", str(ro)])


def test_input_truncated_after_preflight(tmp_path):
    inputs = make_inputs(tmp_path, frames=range(1, 9))
    plan = make_plan(*inputs, str(tmp_path / "o" / "c.####.png"), RenderOptions(jobs=2))
    victim = tmp_path / "T1" / "t1.0006.png"
    victim.write_bytes(victim.read_bytes()[:200])
    with pytest.raises(BaryCompError) as info:
        run_plan(plan)
    assert info.value.exit_code == 1 and info.value.frame == 6 and "t1.0006.png" in str(info.value)
    assert not leftovers(tmp_path / "o")
    for name in os.listdir(tmp_path / "o"):
        read_file(tmp_path / "o" / name)


def test_input_deleted_after_preflight_via_cli(tmp_path):
    inputs = make_inputs(tmp_path, frames=range(1, 61), size=(120, 160))
    victim = tmp_path / "W" / "w.0055.png"
    proc = cli(*inputs, "-o", tmp_path / "o" / "c.####.png", "-w", SLOW_CHAIN, "-j", "2")
    wait_for_files(tmp_path / "o", 1)
    victim.unlink()
    _, err = proc.communicate(timeout=600)
    assert proc.returncode == 1, err
    assert "w.0055.png" in err and "frame 55" in err and err.count("\n") <= 3


@pytest.mark.cpu_levels
@pytest.mark.parametrize("jobs", [1, 2, 3])
def test_deterministic_across_jobs_and_chunks(tmp_path, jobs):
    inputs = make_inputs(tmp_path, frames=range(1001, 1011), size=(40, 56))
    chain = "temporal=radius_frames=2,dither=method=floyd-steinberg:levels=4:seed=3,grain=strength=0.2:seed=9"
    outs = {}
    for name, frames in (("full", "1001-1010"), ("a", "1001-1004"), ("b", "1005-1010")):
        folder = "chunks" if name in "ab" else f"full{jobs}"
        plan = make_plan(
            *inputs,
            str(tmp_path / folder / "c.####.exr"),
            RenderOptions(frames=frames, chain=chain, jobs=jobs, overwrite=True),
        )
        run_plan(plan)
        outs[folder] = tmp_path / folder
    for f in range(1001, 1011):
        assert (outs[f"full{jobs}"] / f"c.{f}.exr").read_bytes() == (outs["chunks"] / f"c.{f}.exr").read_bytes()
    if jobs == 1:
        # The anchor: the chunked frames also equal numpy's chain (the temporal window taken
        # from the whole sequence) and blend, to half-float precision.
        w_all = {f: references.png_values(tmp_path / "W" / f"w.{f}.png") for f in range(1001, 1011)}

        def diffuse(w):
            v = np.clip(references.srgb_encode(w), 0, 1)
            return references.srgb_decode(references.error_diffusion(v, 4, references.FLOYD_STEINBERG))

        for f in range(1001, 1011):
            window_mean = references.temporal(w_all, f, 2)
            want = reference_frame(tmp_path, f, [lambda _, mean=window_mean: mean, diffuse, grain(0.2, 1.5, 9, f)])
            np.testing.assert_allclose(read_file(outs["chunks"] / f"c.{f}.exr"), want, rtol=1e-3, atol=1e-4)
    if jobs > 1:
        plan = make_plan(*inputs, str(tmp_path / "one" / "c.####.exr"), RenderOptions(chain=chain, jobs=1))
        run_plan(plan)
        for f in range(1001, 1011):
            assert (tmp_path / "one" / f"c.{f}.exr").read_bytes() == (outs[f"full{jobs}"] / f"c.{f}.exr").read_bytes()


def test_nan_and_inf_policy(tmp_path):
    t0 = np.full((4, 4, 3), 0.25, np.float32)
    t1 = np.full((4, 4, 3), 0.75, np.float32)
    w = np.full((4, 4, 3), 0.25, np.float32)  # not 0.5: T0 and T1 must be told apart
    t0[0, 0, 0] = np.nan
    t1[1, 1, 1] = np.inf
    w[2, 2, 2] = np.nan
    w[3, 3, 0] = np.inf
    for name, px in (("t0", t0), ("t1", t1), ("w", w)):
        write_sequence(tmp_path / name, name, {1: px}, ext="exr", pixel_type="float")
    plan = make_plan(
        str(tmp_path / "t0"),
        str(tmp_path / "t1"),
        str(tmp_path / "w"),
        str(tmp_path / "o.exr"),
        RenderOptions(exr_type="float"),
    )
    summary = run_plan(plan)
    got = read_file(tmp_path / "o.exr")
    assert np.isfinite(got).all()
    assert got[0, 0, 0] == pytest.approx(0.25 * 0.75)  # T0 NaN written as 0
    assert got[2, 2, 2] == pytest.approx(0.25)  # W NaN is 0: T0
    assert got[3, 3, 0] == pytest.approx(0.75)  # W +Inf clamps to 1: T1
    assert summary.nonfinite == {1: {"T0": 1, "T1": 1, "W": 2}}
