"""Independent numpy references of the W filters and of the blend, for the anchor tests.

Each function is written from the filter's documented definition (its docstring and the
README), in float64, without importing ``filters`` or ``compositor``: an anchor compares the
code under test with these, so they must not share its mistakes.
"""

from __future__ import annotations

import colorsys

import numpy as np

# --- colour -----------------------------------------------------------------------------------


def srgb_encode(x):
    """IEC 61966-2-1 encoding, extended to all reals by odd symmetry (as documented)."""
    x = np.asarray(x, np.float64)
    a = np.abs(x)
    with np.errstate(invalid="ignore"):
        y = np.where(a <= 0.0031308, 12.92 * a, 1.055 * a ** (1 / 2.4) - 0.055)
    return np.copysign(y, x)


def srgb_decode(x):
    x = np.asarray(x, np.float64)
    a = np.abs(x)
    with np.errstate(invalid="ignore"):
        y = np.where(a <= 0.04045, a / 12.92, ((a + 0.055) / 1.055) ** 2.4)
    return np.copysign(y, x)


#: Linear Rec.709 (sRGB primaries, D65) to CIE XYZ, from ITU-R BT.709's chromaticities.
REC709_TO_XYZ = np.array(
    [
        [0.4123908, 0.3575843, 0.1804808],
        [0.2126390, 0.7151687, 0.0721923],
        [0.0193308, 0.1191948, 0.9505322],
    ]
)
# Oklab (Ottosson 2020): M1 (XYZ -> LMS) and M2 (cube-root LMS -> Lab).
_M1 = np.array(
    [
        [0.8189330101, 0.3618667424, -0.1288597137],
        [0.0329845436, 0.9293118715, 0.0361456387],
        [0.0482003018, 0.2643662691, 0.6338517070],
    ]
)
_M2 = np.array(
    [
        [0.2104542553, 0.7936177850, -0.0040720468],
        [1.9779984951, -2.4285922050, 0.4505937099],
        [0.0259040371, 0.7827717662, -0.8086757660],
    ]
)


def _rgb_to_lms(rgb_to_xyz=REC709_TO_XYZ):
    # Documented in bary_comp/filters/colour.py: M1 is rescaled so that the working white RGB (1, 1, 1)
    # lands on LMS (1, 1, 1), the achromatic axis (Oklab's own M1 misses it by about 1e-4).
    m = _M1 @ rgb_to_xyz
    return m / m.sum(axis=1, keepdims=True)


def linear_to_oklab(rgb, rgb_to_xyz=REC709_TO_XYZ):
    return np.cbrt(np.asarray(rgb, np.float64) @ _rgb_to_lms(rgb_to_xyz).T) @ _M2.T


def oklab_to_linear(lab, rgb_to_xyz=REC709_TO_XYZ):
    lms = np.asarray(lab, np.float64) @ np.linalg.inv(_M2).T
    return lms**3 @ np.linalg.inv(_rgb_to_lms(rgb_to_xyz)).T


def hue_oklch(lin, shift_deg):
    """Rotate the OkLCh hue of linear RGB by ``shift_deg`` (counter-clockwise in (a, b))."""
    lab = linear_to_oklab(lin)
    c, h = np.hypot(lab[..., 1], lab[..., 2]), np.arctan2(lab[..., 2], lab[..., 1])
    h = h + np.radians(shift_deg)
    return oklab_to_linear(np.stack([lab[..., 0], c * np.cos(h), c * np.sin(h)], axis=-1))


def saturation_oklch(lin, factor):
    lab = linear_to_oklab(lin)
    lab[..., 1:] *= factor
    return oklab_to_linear(lab)


def hue_hsv(d, shift_deg):
    """HSV hue rotation of display-encoded RGB in [0, 1], with the standard library's HSV."""
    out = np.empty(np.shape(d), np.float64)
    for idx in np.ndindex(*np.shape(d)[:-1]):
        h, s, v = colorsys.rgb_to_hsv(*(float(x) for x in d[idx]))
        out[idx] = colorsys.hsv_to_rgb((h + shift_deg / 360.0) % 1.0, s, v)
    return out


def saturation_hsv(d, factor):
    """Documented: ``v - (v - rgb) * factor`` with ``v = max(r, g, b)``."""
    d = np.asarray(d, np.float64)
    v = d.max(axis=-1, keepdims=True)
    return v - (v - d) * factor


# --- tone curves (display-encoded values, per channel) ----------------------------------------


def _spow(x, p):
    return np.copysign(np.abs(x) ** p, x)


def levels(d, in_black=0.0, in_white=1.0, gamma=1.0, out_black=0.0, out_white=1.0):
    x = (np.asarray(d, np.float64) - in_black) / (in_white - in_black)
    return out_black + _spow(x, 1.0 / gamma) * (out_white - out_black)


def gamma(d, g):
    return _spow(np.asarray(d, np.float64), 1.0 / g)


def contrast(d, factor, pivot=0.5):
    return pivot + (np.asarray(d, np.float64) - pivot) * factor


def posterize(d, bands, softness):
    n = bands - 1
    u = np.asarray(d, np.float64) * n
    k = np.floor(u)
    f = u - k
    t = np.clip((f - 0.5 + softness / 2) / softness, 0, 1) if softness > 0 else (f >= 0.5) * 1.0
    return (k + t) / n


def ramp(d, stops, values):
    """Piecewise linear through (stops[i], values[i]), held flat outside (written out by hand)."""
    d = np.asarray(d, np.float64)
    out = np.full(d.shape, float(values[-1]))
    out[d < stops[0]] = values[0]
    for (x0, y0), (x1, y1) in zip(zip(stops, values), zip(stops[1:], values[1:])):
        inside = (d >= x0) & (d < x1)
        out[inside] = y0 + (d[inside] - x0) * (y1 - y0) / (x1 - x0)
    return out


# --- spatial ----------------------------------------------------------------------------------


def convolve_separable(x, kernel):
    """``x`` (H x W x C) convolved with the 1-D ``kernel`` along both axes, borders reflected
    with the edge sample repeated (``fedcba|abcdef``, numpy's "symmetric"); the reflection is
    repeated when the kernel is wider than the image."""
    x = np.asarray(x, np.float64)
    r = len(kernel) // 2
    out = x
    for axis in (0, 1):
        pad = [(0, 0)] * 3
        pad[axis] = (r, r)
        p = np.pad(out, pad, mode="symmetric")
        n = out.shape[axis]
        out = sum(kernel[i] * np.take(p, np.arange(i, i + n), axis=axis) for i in range(len(kernel)))
    return out


def gaussian_kernel(sigma, radius):
    t = np.arange(-radius, radius + 1, dtype=np.float64)
    k = np.exp(-t * t / (2 * sigma * sigma))
    return k / k.sum()


def gaussian_blur(x, sigma, radius):
    return convolve_separable(x, gaussian_kernel(sigma, radius))


def box_blur(x, width):
    return convolve_separable(x, np.full(width, 1.0 / width))


def window_stack(x, radius, mode):
    """All ``(2r+1)^2`` shifted copies of ``x`` (H x W x C), borders padded with ``mode``;
    returns the stack (n x H x W x C) and the offsets (dy, dx) of its entries."""
    x = np.asarray(x, np.float64)
    h, w = x.shape[:2]
    p = np.pad(x, ((radius, radius), (radius, radius), (0, 0)), mode=mode)
    offs = [(dy, dx) for dy in range(-radius, radius + 1) for dx in range(-radius, radius + 1)]
    stack = np.stack([p[radius + dy : radius + dy + h, radius + dx : radius + dx + w] for dy, dx in offs])
    return stack, offs


def median_blur(x, radius):
    """Window median, borders replicated (OpenCV's ``medianBlur``)."""
    stack, _ = window_stack(x, radius, "edge")
    return np.median(stack, axis=0)


def box_mean(x, radius, mode):
    stack, _ = window_stack(x, radius, mode)
    return stack.mean(axis=0)


def guided_filter(guide, src, radius, eps, mode="reflect"):
    """He, Sun and Tang's guided filter with one-channel guide ``guide`` (H x W x 1) and
    ``src`` (H x W x 1): box means of radius ``radius``."""
    mean_i, mean_p = box_mean(guide, radius, mode), box_mean(src, radius, mode)
    cov = box_mean(guide * src, radius, mode) - mean_i * mean_p
    var = box_mean(guide * guide, radius, mode) - mean_i * mean_i
    a = cov / (var + eps)
    b = mean_p - a * mean_i
    return box_mean(a, radius, mode) * guide + box_mean(b, radius, mode)


def bilateral(x, radius, sigma_value, sigma_px):
    """Bilateral filter over the disc of ``radius``: weight ``exp(-d^2 / (2 sigma_px^2)) *
    exp(-delta^2 / (2 sigma_value^2))``, ``delta`` the sum of absolute channel differences,
    borders reflected with the edge repeated."""
    x = np.asarray(x, np.float64)
    stack, offs = window_stack(x, radius, "symmetric")
    num = np.zeros_like(x)
    den = np.zeros(x.shape[:2] + (1,))
    for s, (dy, dx) in zip(stack, offs):
        if dy * dy + dx * dx > radius * radius:
            continue
        delta = np.abs(s - x).sum(axis=2, keepdims=True)
        wt = np.exp(-(dy * dy + dx * dx) / (2 * sigma_px**2)) * np.exp(-(delta**2) / (2 * sigma_value**2))
        num += wt * s
        den += wt
    return num / den


# --- dither -----------------------------------------------------------------------------------

#: The classic 8x8 Bayer index matrix (Bayer 1973), written out.
BAYER_8 = np.array(
    [
        [0, 32, 8, 40, 2, 34, 10, 42],
        [48, 16, 56, 24, 50, 18, 58, 26],
        [12, 44, 4, 36, 14, 46, 6, 38],
        [60, 28, 52, 20, 62, 30, 54, 22],
        [3, 35, 11, 43, 1, 33, 9, 41],
        [51, 19, 59, 27, 49, 17, 57, 25],
        [15, 47, 7, 39, 13, 45, 5, 37],
        [63, 31, 55, 23, 61, 29, 53, 21],
    ]
)


def ordered_dither(v, levels, thresholds):
    """``floor(v * n + t) / n`` clipped to the ``levels`` levels (``n = levels - 1``)."""
    n = levels - 1
    return np.clip(np.floor(np.asarray(v, np.float64) * n + thresholds), 0, n) / n


def bayer_thresholds(h, w):
    t = (BAYER_8 + 0.5) / 64.0
    return np.tile(t, (-(-h // 8), -(-w // 8)))[:h, :w, None]


def error_diffusion(v, levels, taps):
    """Raster-order error diffusion (left to right, top to bottom) of ``v`` in [0, 1];
    ``taps`` are (dy, dx, weight); error pushed outside the image is dropped."""
    v = np.array(v, np.float64)
    h, w, _ = v.shape
    n = levels - 1
    out = np.zeros_like(v)
    for y in range(h):
        for x in range(w):
            q = np.clip(np.rint(v[y, x] * n), 0, n) / n
            out[y, x] = q
            err = v[y, x] - q
            for dy, dx, wt in taps:
                if 0 <= y + dy < h and 0 <= x + dx < w:
                    v[y + dy, x + dx] += err * wt
    return out


FLOYD_STEINBERG = ((0, 1, 7 / 16), (1, -1, 3 / 16), (1, 0, 5 / 16), (1, 1, 1 / 16))
ATKINSON = ((0, 1, 1 / 8), (0, 2, 1 / 8), (1, -1, 1 / 8), (1, 0, 1 / 8), (1, 1, 1 / 8), (2, 0, 1 / 8))


def cell_means(v, d):
    """Means of ``d x d`` cells (partial edge cells average what they hold)."""
    v = np.asarray(v, np.float64)
    h, w, c = v.shape
    out = np.empty((-(-h // d), -(-w // d), c))
    for i in range(out.shape[0]):
        for j in range(out.shape[1]):
            out[i, j] = v[i * d : (i + 1) * d, j * d : (j + 1) * d].mean(axis=(0, 1))
    return out


def cell_spread(g, d, h, w):
    return np.repeat(np.repeat(g, d, axis=0), d, axis=1)[:h, :w]


LUMA_709 = np.array([0.2126, 0.7152, 0.0722])

# --- blend ------------------------------------------------------------------------------------


def blend(t0, t1, w, *, clamp=True):
    """``C = T1 * W + T0 * (1 - W)`` with W clamped to [0, 1] per channel (the default)."""
    w = np.asarray(w, np.float64)
    if clamp:
        w = np.clip(w, 0.0, 1.0)
    t0, t1 = np.asarray(t0, np.float64), np.asarray(t1, np.float64)
    return t1 * w + t0 * (1.0 - w)


# --- grain ------------------------------------------------------------------------------------


def opencv_default_radius(sigma):
    """Radius of OpenCV's default Gaussian kernel for float images: ``round(8 sigma + 1)``
    taps, made odd."""
    return int(np.floor(np.floor(8 * sigma + 1 + 0.5) / 2))


def grain_texture(h, w, scale_px, seed, frame):
    """Documented: two octaves of ``standard_normal`` float32 noise from
    ``default_rng([seed, frame])`` (fine first), blurred with sigma ``scale_px`` and
    ``3 scale_px`` (reflected borders), each normalised to unit std, mixed 1 : 0.5, then made
    zero-mean and unit-std."""
    rng = np.random.default_rng([seed, frame])
    fine = rng.standard_normal((h, w), dtype=np.float32).astype(np.float64)[..., None]
    coarse = rng.standard_normal((h, w), dtype=np.float32).astype(np.float64)[..., None]
    octaves = []
    for noise, sigma in ((fine, scale_px), (coarse, 3 * scale_px)):
        b = gaussian_blur(noise, sigma, opencv_default_radius(sigma))
        octaves.append(b / b.std())
    g = octaves[0] + 0.5 * octaves[1]
    g -= g.mean()
    return g / g.std()


# --- temporal ---------------------------------------------------------------------------------


def temporal(frames, frame, radius, kind="gaussian", sigma_frames=0.0):
    """Documented: the window ``frame - radius .. frame + radius`` cut to the frames that
    exist, Gaussian weights ``exp(-o^2 / (2 sigma^2))`` (sigma ``radius / 2`` by default)
    renormalised over them, equal weights (box) or the per-pixel median."""
    offs = [o for o in range(-radius, radius + 1) if frame + o in frames]
    stack = np.stack([np.asarray(frames[frame + o], np.float64) for o in offs])
    if kind == "median":
        return np.median(stack, axis=0)
    sigma = sigma_frames or radius / 2
    wts = np.array([np.exp(-o * o / (2 * sigma * sigma)) if kind == "gaussian" else 1.0 for o in offs])
    return np.tensordot(wts / wts.sum(), stack, axes=1)


def png_values(path):
    """An 8-bit sRGB PNG's stored values in linear light (float64), read with OpenImageIO."""
    from tests.imagefiles import read_file

    return srgb_decode(read_file(path).astype(np.float64) / 255.0)
