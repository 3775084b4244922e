"""The barycentric blend ``C = T1 * W + T0 * (1 - W)``, computed as ``T0 + W * (T1 - T0)``,
and its generalisations: several lights over one base (:func:`composite_lights`, with the
weights limited by :func:`limit_weights`) and a tonal ramp of N paintings along one weight
(:func:`composite_ramp`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from bary_comp.settings import RampBasis, WeightPolicy


def composite(t0: np.ndarray, t1: np.ndarray, w: np.ndarray, *, out: np.ndarray | None = None) -> np.ndarray:
    """Blend two images with per-pixel, per-channel weights.

    Parameters
    ----------
    t0, t1 : float32 arrays ``H x W x C``
        The images given at ``W = 0`` and ``W = 1``.
    w : float32 array ``H x W x C`` or ``H x W x 1``
        The weights; a single channel applies to every channel of ``t0``/``t1``. Values are
        used as given: clamping is the caller's choice (values outside [0, 1] extrapolate).
    out : float32 array, optional
        Where to write the result; may be ``t0`` itself (the blend is then done in place).

    Returns
    -------
    float32 array ``H x W x C``. NaN or Inf in any input propagates to the pixels it touches.
    """
    if t0.shape != t1.shape:
        raise ValueError(f"T0 and T1 differ in shape: {t0.shape} vs {t1.shape}")
    if t0.ndim != 3 or w.ndim != 3 or w.shape[:2] != t0.shape[:2] or w.shape[2] not in (1, t0.shape[2]):
        raise ValueError(f"W of shape {w.shape} does not fit images of shape {t0.shape}")
    for name, a in (("t0", t0), ("t1", t1), ("w", w)):
        if a.dtype != np.float32:
            raise TypeError(f"{name} must be float32, got {a.dtype}")
    if out is None:
        out = np.empty_like(t0)
    elif out.shape != t0.shape or out.dtype != np.float32:
        raise ValueError(f"out must be float32 of shape {t0.shape}")
    with np.errstate(over="ignore", invalid="ignore"):
        for rows in _strips(t0):
            _blend_rows(t0[rows], t1[rows], w[rows], out[rows])
    return out


# Frames are blended in strips of rows small enough to stay in the CPU cache, so the three
# passes of the blend cost about one pass over memory.
_STRIP_BYTES = 1 << 19


def _strips(image: np.ndarray):
    h, width, c = image.shape
    step = max(1, _STRIP_BYTES // max(1, width * c * 4))
    for y in range(0, h, step):
        yield slice(y, min(h, y + step))


def _blend_rows(t0: np.ndarray, t1: np.ndarray, w: np.ndarray, out: np.ndarray) -> None:
    # The difference goes to its own buffer: out may be t0, t1 or w themselves.
    diff = np.subtract(t1, t0)
    np.multiply(diff, w, out=diff)
    np.add(t0, diff, out=out)


def blend_weights(
    w: np.ndarray, *, clamp: bool, alpha_weight: bool, finite: bool = False, bounded: bool = False
) -> np.ndarray:
    """The weights the pipeline blends with: W clamped to [0, 1] (NaN as 0, +/-Inf to the
    bounds) unless ``clamp`` is False, plus, with ``alpha_weight``, a last channel holding the
    mean of W's channels (the weight of alpha). ``finite`` promises that W holds no NaN/Inf
    (as the loader leaves it), ``bounded`` that it is finite and in [0, 1] already (as decoded
    from integer codes): W is then clamped in one pass, or used as it is, without a copy."""
    with np.errstate(over="ignore", invalid="ignore"):
        if bounded or (finite and not clamp):
            weights = w
        elif finite:
            weights = np.clip(w, np.float32(0.0), np.float32(1.0))
        elif clamp:
            weights = np.fmax(w, np.float32(0.0))
            np.fmin(weights, np.float32(1.0), out=weights)
        else:
            weights = np.nan_to_num(w, nan=0.0, posinf=1.0, neginf=0.0)
    channels = w.shape[2]
    if not (alpha_weight and channels > 1):
        return weights
    if channels != 3:
        return np.concatenate([weights, weights.mean(axis=2, keepdims=True, dtype=np.float32)], axis=2)
    import cv2

    # OpenCV's channel copy is several times faster than numpy's strided one; the mean is
    # numpy's own ((r + g) + b) / 3, each step rounded once: the same bits at every CPU level
    # and wherever the pixel sits in a band (OpenCV's transform rounds an array's last pixels
    # otherwise).
    spread = cv2.cvtColor(weights, cv2.COLOR_RGB2RGBA)
    mean = spread[:, :, 3]
    np.add(weights[:, :, 0], weights[:, :, 1], out=mean)
    mean += weights[:, :, 2]
    mean /= np.float32(3)
    return spread


def limit_weights(weights: Sequence[np.ndarray], policy: WeightPolicy | str) -> list[np.ndarray]:
    """The weights of several lights under a :class:`~bary_comp.settings.WeightPolicy`.

    ``weights`` have been through :func:`blend_weights`. ``normalize`` clamps each weight to
    [0, 1] (NaN as 0, +/-Inf to the bounds, as :func:`blend_weights` does) and divides the
    weights of each pixel and channel by their sum where that sum exceeds 1, so
    :func:`composite_lights` stays inside the per-channel box of its paintings; it returns new
    arrays, of the channel count the weights broadcast to (a 1-channel weight beside 3-channel
    ones becomes 3 channels, as the sums differ per channel). One light's weight in [0, 1] comes
    back bit for bit. ``clamp`` and ``free`` return the weights as they are (the clamp, or
    none, was :func:`blend_weights`'s).
    """
    _check_weights(weights)
    if WeightPolicy(policy) is not WeightPolicy.normalize:
        return list(weights)
    shape = np.broadcast_shapes(*(w.shape for w in weights))
    limited = [np.empty(shape, np.float32) for _ in weights]
    sums = _strip_buffer(limited[0], shape[2])
    with np.errstate(over="ignore", invalid="ignore"):
        for rows in _strips(limited[0]):
            total = sums[: rows.stop - rows.start]
            # np.clip copies and clamps in one pass, Inf included, but keeps NaN, and a NaN
            # weight makes its sum NaN: only then are the strip's weights clamped again with
            # fmax, which takes NaN as 0.
            for clip in (np.clip, _clip_nan_as_0):
                for k, (w, part) in enumerate(zip(weights, (x[rows] for x in limited))):
                    clip(w[rows], np.float32(0.0), np.float32(1.0), out=part)
                    if k == 0:
                        np.copyto(total, part)
                    else:
                        np.add(total, part, out=total)
                if _all_finite(total):
                    break
            # A factor 1 / max(sum, 1) leaves weights that sum to 1 or less exactly as they are.
            np.maximum(total, np.float32(1.0), out=total)
            np.divide(np.float32(1.0), total, out=total)
            for x in limited:
                np.multiply(x[rows], total, out=x[rows])
    return limited


def composite_lights(
    base: np.ndarray, paintings: Sequence[np.ndarray], weights: Sequence[np.ndarray], *, out: np.ndarray | None = None
) -> np.ndarray:
    """Several lights over one base: ``C = T0 + sum_i W_i * (T1_i - T0)`` per pixel and channel.

    Parameters
    ----------
    base : float32 array ``H x W x C``
        T0, the painting where every weight is 0.
    paintings, weights : sequences of the same length K >= 1
        Each light's lit painting T1_i (float32 ``H x W x C``) and weight W_i (float32
        ``H x W x C`` or ``H x W x 1``), as :func:`limit_weights` leaves them. A NaN weight
        counts as 0, +Inf as 1 and -Inf as 0, as :func:`blend_weights` makes them.
    out : float32 array, optional
        Where to write the result; may be ``base`` or any painting or weight.

    Returns
    -------
    float32 array ``H x W x C``; with one light bit for bit ``composite(base, paintings[0],
    weights[0])`` (for finite weights). NaN or Inf in a painting propagates to the pixels it
    touches. The lights are summed in order, so another order differs by rounding only.
    """
    if len(paintings) != len(weights) or not paintings:
        raise ValueError(f"{len(paintings)} paintings and {len(weights)} weights: need one weight per painting")
    _check_images("base", base, [("painting", p) for p in paintings])
    _check_weights(weights, base)
    out = _output(out, base)
    total, diff, fixed = (_strip_buffer(base, c) for c in (base.shape[2], base.shape[2], base.shape[2]))
    with np.errstate(over="ignore", invalid="ignore"):
        for rows in _strips(base):
            n = rows.stop - rows.start
            t0 = base[rows]
            for k, (painting, w) in enumerate(zip(paintings, weights)):
                # The first light's term goes straight to the sum, as composite's one term does.
                term = total[:n] if k == 0 else diff[:n]
                np.subtract(painting[rows], t0, out=term)
                np.multiply(term, _finite(w[rows], fixed), out=term)
                if k:
                    np.add(total[:n], term, out=total[:n])
            np.add(t0, total[:n], out=out[rows])
    return out


def composite_ramp(
    paintings: Sequence[np.ndarray],
    w: np.ndarray,
    knots: Sequence[float],
    basis: RampBasis | str = RampBasis.linear,
    *,
    clamp: bool,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """A tonal ramp: ``C = sum_k B_k(W) * P_k`` per pixel and channel, ``sum_k B_k = 1``.

    Parameters
    ----------
    paintings : N >= 2 float32 arrays ``H x W x C``
        P_0 ... P_(N-1), P_k the painting at ``W = knots[k]``.
    w : float32 array ``H x W x C`` or ``H x W x 1``
        The weight (NaN as 0, +Inf as 1, -Inf as 0, as :func:`blend_weights` makes them).
    knots : N finite, strictly increasing floats
    basis : ``linear`` or ``bernstein``
        ``linear``: B_k is the hat function that is 1 at knot k and 0 at the other knots, so
        at a knot the result is that knot's painting (to float32 rounding), computed as
        ``P_0 + sum_k r_k * (P_(k+1) - P_k)``, ``r_k = clip((W - knot_k) / (knot_(k+1) -
        knot_k), 0, 1)``. ``bernstein``: ``B_k(u) = C(N-1, k) u^k (1 - u)^(N-1-k)`` (smooth),
        with u = W mapped through the piecewise-linear map that sends knot k to k/(N-1), so
        evenly spaced knots from 0 to 1 leave W as it is; only the end knots give their
        painting (P_0 at the first knot, P_(N-1) at the last, to rounding), the paintings
        between pull the curve without being reached. Evaluated by de Casteljau's repeated
        blends, which keeps it inside the box of the paintings for u in [0, 1].
    clamp : bool
        True: W below the first knot gives P_0 and above the last P_(N-1). False: the first
        and last segments extrapolate (HDR), as :func:`composite` does with W outside [0, 1].
    out : float32 array, optional
        Where to write the result; may be any painting or ``w``.

    Returns
    -------
    float32 array ``H x W x C``. With N = 2 at knots (0, 1), either basis, bit for bit
    ``composite(P_0, P_1, W)`` (for W in [0, 1], or any finite W with ``clamp=False``). NaN or
    Inf in a painting propagates to the pixels it touches.
    """
    if len(paintings) < 2:
        raise ValueError(f"a ramp needs at least two paintings, got {len(paintings)}")
    first, *rest = paintings
    _check_images("P0", first, [(f"P{k}", p) for k, p in enumerate(rest, start=1)])
    _check_weights([w], first)
    segments = _segments(knots, len(paintings))
    basis = RampBasis(basis)
    out = _output(out, first)
    channels = first.shape[2]
    fixed, share, part = (_strip_buffer(first, w.shape[2]) for _ in range(3))
    with np.errstate(over="ignore", invalid="ignore"):
        if basis is RampBasis.linear:
            total, diff = _strip_buffer(first, channels), _strip_buffer(first, channels)
            for rows in _strips(first):
                n = rows.stop - rows.start
                wr = _finite(w[rows], fixed)
                for k, segment in enumerate(segments):
                    r = _segment_share(wr, segment, share[:n], clamp=clamp, first=k == 0, last=k == len(segments) - 1)
                    term = total[:n] if k == 0 else diff[:n]
                    np.subtract(paintings[k + 1][rows], paintings[k][rows], out=term)
                    np.multiply(term, r, out=term)
                    if k:
                        np.add(total[:n], term, out=total[:n])
                np.add(first[rows], total[:n], out=out[rows])
        else:
            # Compared as float32, as the knots are used: linspace's 0.6000000000000001 is 3/5.
            even = all(np.float32(x) == np.float32(k / len(segments)) for k, x in enumerate(knots))
            levels = [_strip_buffer(first, channels) for _ in segments]
            diff = _strip_buffer(first, channels)
            for rows in _strips(first):
                n = rows.stop - rows.start
                u = _bernstein_parameter(_finite(w[rows], fixed), segments, share[:n], part[:n], clamp=clamp, even=even)
                _de_casteljau([p[rows] for p in paintings], u, [b[:n] for b in levels], diff[:n], out[rows])
    return out


def _segments(knots: Sequence[float], count: int) -> list[tuple[np.float32, np.float32]]:
    """Each segment's first knot and width in float32: W equal to a knot (as float32) then
    gives a share of exactly 0 or 1."""
    values = [float(k) for k in knots]
    if len(values) != count:
        raise ValueError(f"{count} paintings need {count} knots, got {len(values)}")
    if not all(np.isfinite(values)) or any(b <= a for a, b in zip(values, values[1:])):
        raise ValueError(f"knots must be finite and strictly increasing, got {tuple(values)}")
    k32 = [np.float32(v) for v in values]
    if any(b <= a for a, b in zip(k32, k32[1:])):
        raise ValueError(f"knots {tuple(values)} are too close to tell apart in float32")
    return [(a, np.float32(b - a)) for a, b in zip(k32, k32[1:])]


def _segment_share(w, segment, out, *, clamp: bool, first: bool, last: bool) -> np.ndarray:
    """How far W is along one segment, clipped to [0, 1]; without ``clamp`` the first segment
    is not clipped below and the last not above (they extrapolate)."""
    start, width = segment
    share = w
    if start != 0:
        share = np.subtract(share, start, out=out)
    if width != 1:
        # A division, not a multiplication: W at the segment's end gives exactly 1.
        share = np.divide(share, width, out=out)
    low = np.float32(0.0) if clamp or not first else None
    high = np.float32(1.0) if clamp or not last else None
    if low is None and high is None:
        return share
    return np.clip(share, low, high, out=out)


def _bernstein_parameter(w, segments, out, part, *, clamp: bool, even: bool) -> np.ndarray:
    """u: W through the piecewise-linear map that sends knot k to k/(N-1)."""
    if even:  # knots k/(N-1): the map is the identity
        if not clamp:
            return w
        return np.clip(w, np.float32(0.0), np.float32(1.0), out=out)
    last = len(segments) - 1
    for k, segment in enumerate(segments):
        share = _segment_share(w, segment, out if k == 0 else part, clamp=clamp, first=k == 0, last=k == last)
        if k:
            np.add(out, share, out=out)
    if last:
        np.divide(out, np.float32(last + 1), out=out)
    return out


def _de_casteljau(points, u, levels, diff, out) -> None:
    """The Bezier curve of ``points`` at ``u`` by repeated blends ``b_k + u * (b_(k+1) - b_k)``;
    with two points that is :func:`_blend_rows` exactly."""
    degree = len(points) - 1
    for level in range(1, degree + 1):
        source = points if level == 1 else levels
        for k in range(degree - level + 1):
            target = out if level == degree else levels[k]
            np.subtract(source[k + 1], source[k], out=diff)
            np.multiply(diff, u, out=diff)
            np.add(source[k], diff, out=target)


def _clip_nan_as_0(a: np.ndarray, low: np.float32, high: np.float32, *, out: np.ndarray) -> np.ndarray:
    """np.clip, but NaN becomes ``low`` (as in blend_weights)."""
    np.fmax(a, low, out=out)
    return np.fmin(out, high, out=out)


def _all_finite(a: np.ndarray) -> bool:
    """Whether ``a`` holds no NaN or Inf, from two fast reductions (max and min propagate NaN;
    finite values whose range overflows answer False, which only costs the careful path)."""
    return bool(np.isfinite(a.max() - a.min()))


def _finite(w: np.ndarray, buffer: np.ndarray) -> np.ndarray:
    """W as the blends take it: NaN as 0, +Inf as 1, -Inf as 0 (blend_weights' policy), in
    ``buffer`` only where W has any of them."""
    if _all_finite(w):
        return w
    fixed = buffer[: w.shape[0]]
    np.copyto(fixed, w)
    return np.nan_to_num(fixed, copy=False, nan=0.0, posinf=1.0, neginf=0.0)


def _strip_buffer(image: np.ndarray, channels: int) -> np.ndarray:
    """A scratch buffer for one strip of ``image`` (the rows :func:`_strips` gives), ``channels`` deep."""
    h, width, c = image.shape
    step = max(1, _STRIP_BYTES // max(1, width * c * 4))
    return np.empty((min(h, step), width, channels), np.float32)


def _check_images(name: str, first: np.ndarray, others: list[tuple[str, np.ndarray]]) -> None:
    if first.ndim != 3:
        raise ValueError(f"{name} must be H x W x C, got shape {first.shape}")
    for label, image in [(name, first), *others]:
        if image.dtype != np.float32:
            raise TypeError(f"{label} must be float32, got {image.dtype}")
        if image.shape != first.shape:
            raise ValueError(f"{label} differs in shape from {name}: {image.shape} vs {first.shape}")


def _check_weights(weights: Sequence[np.ndarray], image: np.ndarray | None = None) -> None:
    """Weights of 1 channel or of the images' (else of one common) channel count, float32."""
    if not weights:
        raise ValueError("no weights")
    shape = image.shape if image is not None else max((w.shape for w in weights), key=lambda s: s[-1])
    for w in weights:
        if w.dtype != np.float32:
            raise TypeError(f"weights must be float32, got {w.dtype}")
        if w.ndim != 3 or w.shape[:2] != shape[:2] or w.shape[2] not in (1, shape[2]):
            raise ValueError(f"a weight of shape {w.shape} does not fit {shape}")


def _output(out: np.ndarray | None, like: np.ndarray) -> np.ndarray:
    if out is None:
        return np.empty_like(like)
    if out.shape != like.shape or out.dtype != np.float32:
        raise ValueError(f"out must be float32 of shape {like.shape}")
    return out
