"""Dask: a real LocalCluster with two worker processes on loopback gives the bytes of a local run."""

import os

import dask.distributed  # noqa: F401 - a test dependency (".[test]"): missing, the tests must fail, not skip
import numpy as np
import pytest

from bary_comp.pipeline.entry import render
from tests.pipeline.test_faults import make_inputs


@pytest.fixture(scope="module")
def cluster():
    from dask.distributed import LocalCluster

    # ":0": any free port; another LocalCluster on the machine may hold the default 8787.
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=":0") as c:
        yield c


@pytest.mark.cpu_levels
def test_dask_output_is_byte_identical_to_local(tmp_path, cluster):
    inputs = make_inputs(tmp_path, frames=range(1001, 1011), size=(40, 56))
    chain = "temporal=radius_frames=1,dither=method=atkinson:levels=3:seed=2"
    render(*inputs, str(tmp_path / "local" / "c.####.exr"), chain=chain)
    summary = render(*inputs, str(tmp_path / "dask" / "c.####.exr"), chain=chain, scheduler=cluster.scheduler_address)
    assert summary.frames_rendered == 10
    names = sorted(os.listdir(tmp_path / "local"))
    assert sorted(os.listdir(tmp_path / "dask")) == names
    for name in names:
        assert (tmp_path / "local" / name).read_bytes() == (tmp_path / "dask" / name).read_bytes()
    # The anchor: the Dask frames also equal numpy's temporal mean (radius 1, sigma 0.5),
    # Atkinson dither to 3 levels and blend of the stored values, to half-float precision.
    from tests.filters import references as ref
    from tests.imagefiles import read_file

    stored = {
        k: {f: ref.png_values(tmp_path / k / f"{k.lower()}.{f}.png") for f in range(1001, 1011)}
        for k in ("T0", "T1", "W")
    }
    for f in range(1001, 1011):
        v = np.clip(ref.srgb_encode(ref.temporal(stored["W"], f, 1)), 0, 1)
        w = ref.srgb_decode(ref.error_diffusion(v, 3, ref.ATKINSON))
        want = ref.blend(stored["T0"][f], stored["T1"][f], w)
        np.testing.assert_allclose(read_file(tmp_path / "dask" / f"c.{f}.exr"), want, rtol=1e-3, atol=1e-4)


@pytest.mark.cpu_levels
def test_dask_equals_local_with_carried_and_boiling_patterns(tmp_path, cluster):
    from tests.pipeline.test_medium_render import CHAIN, FRAMES, assert_same_bytes

    inputs = make_inputs(tmp_path, frames=FRAMES, size=(40, 56))
    render(*inputs, str(tmp_path / "local" / "c.####.exr"), chain=CHAIN)
    render(*inputs, str(tmp_path / "dask" / "c.####.exr"), chain=CHAIN, scheduler=cluster.scheduler_address)
    assert_same_bytes(tmp_path / "local", tmp_path / "dask")


@pytest.mark.cpu_levels
def test_dask_video_equals_local_video(tmp_path, cluster):
    inputs = make_inputs(tmp_path, frames=range(1, 7), size=(40, 56))
    render(*inputs, str(tmp_path / "local.mkv"))
    render(*inputs, str(tmp_path / "dask.mkv"), scheduler=cluster.scheduler_address)
    import av

    def frames(path):
        with av.open(str(path)) as c:
            return [f.to_ndarray(format="rgb24") for f in c.decode(video=0)]

    a, b = frames(tmp_path / "local.mkv"), frames(tmp_path / "dask.mkv")
    assert len(a) == len(b) == 6
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_worker_failure_names_the_frame(tmp_path, cluster):
    from bary_comp.errors import BaryCompError
    from bary_comp.pipeline.distributed import run_distributed
    from bary_comp.pipeline.options import RenderOptions
    from bary_comp.pipeline.plan import make_plan

    inputs = make_inputs(tmp_path, frames=range(1, 7), size=(20, 20))
    plan = make_plan(*inputs, str(tmp_path / "o" / "c.####.png"), RenderOptions())
    (tmp_path / "W" / "w.0004.png").write_bytes(b"garbage")
    with pytest.raises(BaryCompError) as info:
        run_distributed(plan, scheduler=cluster.scheduler_address)
    assert "w.0004.png" in str(info.value)


@pytest.mark.cpu_levels
def test_dask_renders_several_lights_and_a_ramp_as_a_local_run(tmp_path, cluster):
    from bary_comp.pipeline.inputs import Light
    from tests.pipeline.lights_refs import write_inputs

    base, (key, rim) = write_inputs(tmp_path, ["key", "rim"])
    lights = [Light("key", key.painting, key.weight, chain="temporal=radius_frames=1"), rim]
    render(output=str(tmp_path / "local" / "c.####.exr"), base=base, lights=lights)
    render(output=str(tmp_path / "dask" / "c.####.exr"), base=base, lights=lights, scheduler=cluster.scheduler_address)
    ramp = dict(ramp=[base, key.painting, rim.painting], w=key.weight, knots=(0, 0.3, 1))
    render(output=str(tmp_path / "local_ramp" / "c.####.exr"), **ramp)
    render(output=str(tmp_path / "dask_ramp" / "c.####.exr"), **ramp, scheduler=cluster.scheduler_address)
    for local, remote in (("local", "dask"), ("local_ramp", "dask_ramp")):
        names = sorted(os.listdir(tmp_path / local))
        assert names == sorted(os.listdir(tmp_path / remote)) and len(names) == 4
        for name in names:
            assert (tmp_path / local / name).read_bytes() == (tmp_path / remote / name).read_bytes(), name


class _Future:
    def __init__(self, exc: BaseException):
        self.exc = exc

    def result(self):
        raise self.exc


def test_a_worker_failure_is_one_error_naming_the_frames_and_own_errors_pass():
    from bary_comp.errors import BlenderFailed, InputError, RenderError
    from bary_comp.pipeline.distributed import task_result

    with pytest.raises(RenderError, match=r"a Dask worker failed on frames 4-9: KeyError: 'x'"):
        task_result(_Future(KeyError("x")), 4, 9, RenderError)
    with pytest.raises(BlenderFailed, match="frames 1-1: OSError"):
        task_result(_Future(OSError("gone")), 1, 1, BlenderFailed)
    own = InputError("bad frame", path="w.0004.exr")
    with pytest.raises(InputError) as caught:
        task_result(_Future(own), 4, 9, RenderError)
    assert caught.value is own
