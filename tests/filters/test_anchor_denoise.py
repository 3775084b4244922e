"""Anchors of the scikit-image denoisers through the CLI: the composite equals scikit-image called
here, directly, on the display-encoded W values read from the file (then the documented clip to
the input's range and the blend). And farm chunks of the temporal denoiser are byte-identical
to one run."""

import numpy as np
import pytest
from skimage import restoration
from typer.testing import CliRunner

from bary_comp.cli.app import render_app

from . import references as ref
from .anchors import assert_composite, random_inputs, render

SIZE = (20, 24)
NOISE = 0.04


#: The Gaussian of W's linear mean kept for this noise: 0.5 px + 8 px per unit of noise.
KEPT_PX = 0.5 + 8.0 * NOISE


def clipped(w, den_display):
    """The documented end of every classical method: back to linear, W's own local linear mean
    kept (``y + G(x - y)``, G a Gaussian of KEPT_PX, reflected borders), clipped to W's
    per-channel range."""
    x = ref.srgb_decode(ref.srgb_encode(w).astype(np.float32))
    y = ref.srgb_decode(den_display)
    y = y + ref.gaussian_blur(x - y, KEPT_PX, ref.opencv_default_radius(KEPT_PX))
    return np.clip(y, w.min(axis=(0, 1)), w.max(axis=(0, 1)))


def wavelet(d, sigma):
    return restoration.cycle_spin(
        d,
        lambda x: restoration.denoise_wavelet(
            x,
            sigma=sigma,
            wavelet="db1",
            mode="soft",
            method="VisuShrink",
            channel_axis=-1,
            convert2ycbcr=False,
            rescale_sigma=True,
        ),
        max_shifts=1,
        channel_axis=-1,
    )


REFERENCES = [
    (
        f"denoise=method=tv:noise_value={NOISE}",
        lambda d: restoration.denoise_tv_chambolle(d, weight=2.0 * NOISE, channel_axis=-1),
    ),
    (
        f"denoise=method=tv:noise_value={NOISE}:strength=2.5",
        lambda d: restoration.denoise_tv_chambolle(d, weight=5.0 * NOISE, channel_axis=-1),
    ),
    (
        f"denoise=method=nlmeans:noise_value={NOISE}:radius_px=2",
        lambda d: restoration.denoise_nl_means(
            d, h=2.8 * NOISE, sigma=NOISE, patch_size=5, patch_distance=2, fast_mode=True, channel_axis=-1
        ),
    ),
    (
        f"denoise=method=nlmeans:noise_value={NOISE}:radius_px=4:strength=0.5",
        lambda d: restoration.denoise_nl_means(
            d, h=1.4 * NOISE, sigma=NOISE, patch_size=5, patch_distance=4, fast_mode=True, channel_axis=-1
        ),
    ),
    (f"denoise=method=wavelet:noise_value={NOISE}", lambda d: wavelet(d, 0.72 * NOISE)),
]


def noisy_inputs(root, rng, frames=(1,)):
    base = rng.random((SIZE[0] // 4 + 1, SIZE[1] // 4 + 1, 3))
    w = {}
    for f in frames:
        up = np.kron(base, np.ones((4, 4, 1)))[: SIZE[0], : SIZE[1]]
        w[f] = np.clip(0.1 + 0.8 * up + 0.05 * rng.standard_normal(up.shape), 0.0, 1.0).astype(np.float32)
    return random_inputs(root, rng, frames=frames, size=SIZE, w=w)


@pytest.mark.parametrize("chain,reference", REFERENCES, ids=[c for c, _ in REFERENCES])
def test_skimage_denoisers_through_the_cli(tmp_path, chain, reference):
    stored = noisy_inputs(tmp_path, np.random.default_rng(1701))
    got = render(tmp_path, "-w", chain)
    w = stored["W"][1]
    # The filter hands scikit-image float32 display values; so does the reference.
    d = ref.srgb_encode(w).astype(np.float32)
    # float32 iterations in scikit-image (TV's 200 steps): a few hundred ulps.
    assert_composite(got, stored, 1, clipped(w, reference(d).astype(np.float64)), tol=2e-5)


def test_the_reference_can_tell_the_settings_apart(tmp_path):
    """The anchors above are not vacuous: another weight gives another composite."""
    stored = noisy_inputs(tmp_path, np.random.default_rng(1701))
    got = render(tmp_path, "-w", f"denoise=method=tv:noise_value={NOISE}")
    w = stored["W"][1]
    other = restoration.denoise_tv_chambolle(ref.srgb_encode(w).astype(np.float32), weight=2.2 * NOISE, channel_axis=-1)
    with pytest.raises(AssertionError):
        assert_composite(got, stored, 1, clipped(w, other.astype(np.float64)), tol=2e-5)


@pytest.mark.cpu_levels
def test_temporal_denoise_farm_chunks_are_byte_identical(tmp_path):
    noisy_inputs(tmp_path, np.random.default_rng(1702), frames=range(1, 8))
    chain = "denoise_temporal=radius_frames=2,denoise=method=guided:guide=t1"

    def run(out, frames):
        r = CliRunner().invoke(
            render_app,
            [
                str(tmp_path / "T0"),
                str(tmp_path / "T1"),
                str(tmp_path / "W"),
                "-o",
                str(out / "c.####.exr"),
                "-q",
                "-w",
                chain,
                "--frames",
                frames,
            ],
        )
        assert r.exit_code == 0, r.output

    run(tmp_path / "whole", "1-7")
    for chunk in ("1-2", "3-5", "6-7"):
        run(tmp_path / "chunks", chunk)
    names = sorted(p.name for p in (tmp_path / "whole").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "chunks").iterdir()) and len(names) == 7
    for name in names:
        assert (tmp_path / "chunks" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name
