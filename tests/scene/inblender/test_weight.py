"""W: a Lambertian sphere under a sun against the cosine law, and the light-group parts summing
to W.

Blender's sun strength is the irradiance (W/m^2) on a surface facing it, and a Lambertian surface
of albedo a under irradiance E has radiance a * E / pi; a pixel holds radiance. So a sun of
strength pi on a white surface facing it gives W = 1, and in general
W = colour * max(0, n . l) * strength / pi (docs/scene-protocol.md, "W's scale").
"""

from __future__ import annotations

import numpy as np

from tests.scene.inblender import cases

HALF = 2.0**-11  # a half float's relative rounding


def sphere_reference():
    """W per pixel centre of the orthographic view of the unit sphere, and where it is defined
    away from the outline and the terminator (where a 128 x 64 sphere's facets show)."""
    camera = cases.SPHERE_CAMERA
    origins, _ = camera.rays()
    x, z = origins[..., 0], origins[..., 2]
    r2 = x * x + z * z
    normal = np.stack([x, -np.sqrt(np.clip(1 - r2, 0, 1)), z], axis=-1)
    cosine = normal @ np.asarray(cases.SUN_TOWARDS)
    w = np.asarray(cases.SPHERE_COLOUR) * np.maximum(cosine, 0)[..., None]
    inside = (r2 < 0.92**2) & (cosine > 0.1)
    return w, inside, r2 > 1.05**2


def test_a_lambertian_sphere_follows_the_cosine_law(rendered):
    expected, inside, outside = sphere_reference()
    got = rendered.image("sphere", "W", "W", 1)
    error = np.abs(got - expected)[inside]
    assert error.max() < 0.01, f"{rendered.blender.name}: max error {error.max():.4f}"
    assert np.all(got[outside] == 0)  # no world: nothing lights the background


def test_a_sun_of_strength_pi_facing_a_white_surface_gives_one(rendered):
    """Where the normal faces the sun, W is the albedo itself."""
    expected, inside, _ = sphere_reference()
    got = rendered.image("sphere", "W", "W", 1)
    facing = inside & (expected[..., 0] > 0.99 * cases.SPHERE_COLOUR[0])
    assert facing.sum() >= 4
    ratio = got[facing] / np.asarray(cases.SPHERE_COLOUR)
    assert np.all(np.abs(ratio - 1) < 0.012), ratio


def test_the_light_group_parts_sum_to_w(rendered):
    """W_<light> for each light and W_world come from the same samples as W: their sum is W up to
    the half floats' rounding of each file."""
    w = rendered.image("lights", "parts", "W", 1)
    parts = [rendered.image("lights", "parts", name, 1) for name in ("W_key", "W_fill", "W_world")]
    bound = HALF * (np.abs(w) + sum(np.abs(p) for p in parts)) + 1e-6
    assert np.all(np.abs(w - sum(parts)) <= bound)
    for part in parts:  # each light contributes: the test cannot pass with empty parts
        assert part.max() > 0.05
    pair = rendered.image("lights", "parts", "W_lamps", 1)
    assert np.all(
        np.abs(pair - parts[0] - parts[1]) <= HALF * (np.abs(pair) + np.abs(parts[0]) + np.abs(parts[1])) + 1e-6
    )


def test_a_coloured_light_gives_coloured_parts(rendered):
    fill = rendered.image("lights", "parts", "W_fill", 1)
    lit = fill[..., 2] > 0.05
    ratio = fill[lit][:, 0] / fill[lit][:, 2]
    assert np.allclose(ratio, 0.5, atol=0.01)


def test_passes_have_their_own_samples_and_frames(rendered):
    """One request: T0 on frame 1 only, W and W_key at 8 spp on both frames (one render: W_key is
    a light group of it), W_fill at 2 spp on frame 2 (a render of its own)."""
    result = rendered.result("lights", "own")
    assert rendered.code("lights", "own") == 0, result
    assert result["written"] == {"W": [1, 2], "W_key": [1, 2], "W_fill": [2], "T0": [1]}
    out = rendered.folder("lights", "own") / "out"
    assert sorted(p.name for p in out.rglob("*.exr")) == [
        "T0.0001.exr",
        "W.0001.exr",
        "W.0002.exr",
        "W_fill.0002.exr",
        "W_key.0001.exr",
        "W_key.0002.exr",
    ]
    # fewer samples, more noise: W_fill at 2 spp against the same light in the 16 spp parts render
    fill_2, fill_16 = rendered.image("lights", "own", "W_fill", 2), rendered.image("lights", "parts", "W_fill", 1)
    rough = lambda image: np.abs(np.diff(image, axis=1)).mean()  # noqa: E731
    assert rough(fill_2) > 1.3 * rough(fill_16)
