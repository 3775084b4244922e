#!/usr/bin/env python3
"""Generate the bary-comp sample sequence: a water-lily still life on a pond.

Three image sequences of the same static scene, seen by the same static camera:

``W``
    A lit render of the proxy geometry, one plain material per object: Lambert lighting from a
    moving sun plus a little sky ambient, soft shadows from shadow rays, and a Fresnel mirror on
    the water (reflections of the sky, the lilies and the sun glint). Scene-linear, in [0, 1].
``T0``
    An ink-wash "shadow" painting of the scene projected on the same geometry: dark, cool,
    desaturated washes with soft edges, ink contours and paper grain. Not lit by the sun.
``T1``
    The fully lit painting of the scene, same projection: warm, saturated, bright, with
    brush-stroke texture. Not lit by the sun either.

A second light and a third painting, for several lights and tonal ramps:

``W_rim``
    The render of a second light alone: a fixed, cool rim light low on the right, behind the
    lilies, that outlines the right-hand edges of the petals, the reeds and the stone (no sky,
    no ambient). The same in every frame.
``T1_rim``
    The painting lit by the rim light: pale, cool silver-blue with its own strokes.
``Tmid``
    A mid-tone painting between the ink wash and the lit painting: dusky, a little violet, for
    a three-painting ramp ``T0, Tmid, T1`` along W.

Only the sun moves (it sweeps from left to right and sinks a little over the sequence), so only W
changes from frame to frame; the paintings (and W_rim) are the same image in every frame. The
compositor's blend ``C = T0 + W * (T1 - T0)`` then shows the lit painting where W is bright and
the ink-wash painting in the shadows; ``C = T0 + W * (T1 - T0) + W_rim * (T1_rim - T0)`` adds the
rim light.

Everything is a vectorised numpy ray caster (ray-plane, ray-disc, ray-ellipsoid over whole
images) and seeded procedural noise, so the output is deterministic: regenerating gives the same
bytes. Only numpy and OpenImageIO are needed.

    python generate.py                          # the committed set: 480x270, 24 frames, PNG
    python generate.py --width 1920 --height 1080 --format exr --out /tmp/lily_exr
"""

import argparse
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

SEED = 1001
F64 = np.float64

# Object classes (the "plain materials" of W).
WATER, PAD, PETAL, HEART, STONE, REED, CATTAIL = range(7)

THIN = (PETAL,)  # translucent for shadow rays
PETAL_TRANSMIT = 0.4

# Linear albedos of the plain W materials.
ALBEDO = {
    WATER: (0.50, 0.58, 0.56),
    PAD: (0.46, 0.62, 0.30),
    PETAL: (0.92, 0.84, 0.86),
    HEART: (0.95, 0.80, 0.35),
    STONE: (0.52, 0.50, 0.46),
    REED: (0.44, 0.54, 0.26),
    CATTAIL: (0.36, 0.26, 0.18),
}


# --------------------------------------------------------------------------------------------
# Colour and small numerical helpers
# --------------------------------------------------------------------------------------------


def srgb_encode(x: np.ndarray) -> np.ndarray:
    """Linear -> sRGB-encoded (the sRGB OETF), clipped to [0, 1]."""
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def srgb_decode(v: np.ndarray) -> np.ndarray:
    """sRGB-encoded -> linear."""
    v = np.asarray(v, dtype=F64)
    return np.where(v <= 0.04045, v / 12.92, np.power((v + 0.055) / 1.055, 2.4))


def rgb(*c: float) -> np.ndarray:
    """A colour given as sRGB-encoded display values, returned linear."""
    return srgb_decode(np.array(c, dtype=F64))


def normalize(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def smoothstep(e0: float, e1: float, x: np.ndarray) -> np.ndarray:
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def mix(a, b, t):
    """Linear interpolation of colours a -> b by a per-pixel (or scalar) weight t."""
    t = np.asarray(t, dtype=F64)
    if t.ndim:
        t = t[..., None]
    return a + (b - a) * t


def gaussian_blur(img: np.ndarray, sigma: float) -> np.ndarray:
    """Separable Gaussian blur with clamped edges (loops over kernel taps, not pixels)."""
    if sigma < 0.3:
        return img.copy()
    r = int(np.ceil(3.0 * sigma))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    k /= k.sum()
    out = img
    for axis in (0, 1):
        pad = [(0, 0)] * img.ndim
        pad[axis] = (r, r)
        p = np.pad(out, pad, mode="edge")
        n = out.shape[axis]
        acc = np.zeros_like(out, dtype=F64)
        for i, w in enumerate(k):
            acc += w * np.take(p, np.arange(i, i + n), axis=axis)
        out = acc
    return out


# --------------------------------------------------------------------------------------------
# Procedural noise (hash-based value noise; deterministic across platforms)
# --------------------------------------------------------------------------------------------


def _hash01(ix: np.ndarray, iy: np.ndarray, seed: int) -> np.ndarray:
    h = ix.astype(np.int64).astype(np.uint32) * np.uint32(0x8DA6B343)
    h ^= iy.astype(np.int64).astype(np.uint32) * np.uint32(0xD8163841)
    h ^= np.uint32((seed * 0x9E3779B1) & 0xFFFFFFFF)
    h ^= h >> np.uint32(13)
    h *= np.uint32(0x5BD1E995)
    h ^= h >> np.uint32(15)
    h *= np.uint32(0x27D4EB2F)
    h ^= h >> np.uint32(16)
    return h.astype(F64) / 4294967295.0


def value_noise(x: np.ndarray, y: np.ndarray, seed: int) -> np.ndarray:
    """Smooth value noise in [0, 1] with unit lattice spacing."""
    fx, fy = np.floor(x), np.floor(y)
    tx, ty = x - fx, y - fy
    tx = tx * tx * tx * (tx * (tx * 6 - 15) + 10)
    ty = ty * ty * ty * (ty * (ty * 6 - 15) + 10)
    ix, iy = fx.astype(np.int64), fy.astype(np.int64)
    a = _hash01(ix, iy, seed)
    b = _hash01(ix + 1, iy, seed)
    c = _hash01(ix, iy + 1, seed)
    d = _hash01(ix + 1, iy + 1, seed)
    return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty


def fbm(x, y, seed: int, octaves: int = 4, gain: float = 0.5) -> np.ndarray:
    """Fractal sum of value noise, normalised to about [0, 1]."""
    total = np.zeros(np.broadcast(x, y).shape)
    amp, norm, f = 1.0, 0.0, 1.0
    for o in range(octaves):
        # Rotate each octave a little so lattice artefacts do not line up.
        c, s = np.cos(0.5 * o), np.sin(0.5 * o)
        total += amp * value_noise(f * (c * x - s * y) + 17.1 * o, f * (s * x + c * y) - 9.3 * o, seed + 101 * o)
        norm += amp
        amp *= gain
        f *= 2.03
    return total / norm


# --------------------------------------------------------------------------------------------
# Scene: a pond (plane y = 0), lily pads (notched discs), flowers (ellipsoid petals),
# a stone and reeds (ellipsoids)
# --------------------------------------------------------------------------------------------


@dataclass
class Disc:
    """A horizontal lily pad: a disc at height y with a wobbly rim and a wedge-shaped notch."""

    cls: int
    inst: int
    center: np.ndarray  # (x, y, z)
    radius: float
    notch: float  # direction of the notch (radians, in the xz plane)
    notch_half: float  # half-angle of the notch wedge
    wobble: float  # phase of the rim wobble

    def bound(self):
        return self.center, self.radius * 1.1

    def local(self, p):
        dx, dz = p[:, 0] - self.center[0], p[:, 2] - self.center[2]
        r = np.hypot(dx, dz)
        ang = np.arctan2(dz, dx) - self.notch
        ang = (ang + np.pi) % (2 * np.pi) - np.pi  # angle from the notch, in [-pi, pi)
        return r / self.radius, ang

    def rim(self, ang):
        w = self.wobble
        return 1.0 + 0.035 * np.sin(3 * ang + w) + 0.02 * np.sin(7 * ang + 2 * w)

    def intersect(self, o, d):
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (self.center[1] - o[:, 1]) / d[:, 1]
        t = np.where(np.isfinite(t) & (t > 1e-6), t, np.inf)
        p = o + d * np.where(np.isfinite(t), t, 0.0)[:, None]
        r, ang = self.local(p)
        notch = self.notch_half * np.clip(r * 1.6, 0.3, 1.0)  # the slit narrows to the centre
        inside = (r <= self.rim(ang)) & (np.abs(ang) > notch)
        return np.where(inside, t, np.inf)

    def normal(self, p):
        n = np.zeros_like(p)
        n[:, 1] = 1.0
        return n


@dataclass
class Ellipsoid:
    cls: int
    inst: int
    center: np.ndarray
    axes: np.ndarray  # semi-axes along the rows of rot
    rot: np.ndarray  # rows: the local x, y, z axes in world space
    part: int = 0  # index within its object (petals), for painting

    def bound(self):
        return self.center, float(np.max(self.axes))

    def __post_init__(self):
        # World -> unit-sphere space (row vectors): v_unit = v @ M.
        self.M = np.ascontiguousarray(self.rot.T / self.axes)

    def _to_unit(self, v):
        m = self.M
        return v[:, 0:1] * m[0] + v[:, 1:2] * m[1] + v[:, 2:3] * m[2]

    def intersect(self, o, d):
        ou = self._to_unit(o - self.center)
        du = self._to_unit(d)
        a = np.einsum("ij,ij->i", du, du)
        b = np.einsum("ij,ij->i", ou, du)
        c = np.einsum("ij,ij->i", ou, ou) - 1.0
        disc = b * b - a * c
        ok = disc >= 0
        sq = np.sqrt(np.where(ok, disc, 0.0))
        t0 = (-b - sq) / a
        t1 = (-b + sq) / a
        t = np.where(t0 > 1e-6, t0, np.where(t1 > 1e-6, t1, np.inf))
        return np.where(ok, t, np.inf)

    def local(self, p):
        return self._to_unit(p - self.center)

    def normal(self, p):
        lu = self.local(p)
        return normalize((lu / self.axes) @ self.rot)


@dataclass
class Group:
    """Primitives sharing one bounding sphere (tested first, so most rays skip the group)."""

    prims: list
    center: np.ndarray = field(init=False)
    radius: float = field(init=False)

    def __post_init__(self):
        lo = np.min([p.bound()[0] - p.bound()[1] for p in self.prims], axis=0)
        hi = np.max([p.bound()[0] + p.bound()[1] for p in self.prims], axis=0)
        self.center = 0.5 * (lo + hi)
        self.radius = float(max(np.linalg.norm(p.bound()[0] - self.center) + p.bound()[1] for p in self.prims))
        self.pc = np.array([p.bound()[0] for p in self.prims], dtype=F64)
        self.pr = np.array([p.bound()[1] for p in self.prims], dtype=F64)
        self.pc2 = np.einsum("ij,ij->i", self.pc, self.pc)


def _frame(long_axis):
    """Rows: long_axis and two axes perpendicular to it (the second one horizontal)."""
    a = normalize(np.asarray(long_axis, dtype=F64))
    side = np.cross([0.0, 1.0, 0.0], a)
    if np.linalg.norm(side) < 1e-6:
        side = np.array([1.0, 0.0, 0.0])
    b = normalize(side)
    c = np.cross(a, b)
    return np.stack([a, b, c])


def flower(inst, x, z, y, size, openness, rng):
    """A water lily: three rings of petals (ellipsoids) around a yellow heart."""
    prims, part = [], 0
    base = np.array([x, y, z])
    rings = [  # (count, length, tilt in degrees)
        (11, 0.24, 14 + 18 * (1 - openness)),
        (9, 0.20, 38 + 15 * (1 - openness)),
        (7, 0.15, 62 + 8 * (1 - openness)),
    ]
    phase = rng.uniform(0, 2 * np.pi)
    for ring, (count, length, tilt) in enumerate(rings):
        for k in range(count):
            phi = phase + 2 * np.pi * (k + 0.5 * ring) / count + rng.uniform(-0.12, 0.12)
            th = np.radians(tilt + rng.uniform(-6, 6))
            ln = size * length * rng.uniform(0.9, 1.08)
            axis = np.array([np.cos(phi) * np.cos(th), np.sin(th), np.sin(phi) * np.cos(th)])
            rot = _frame(axis)
            ctr = base + axis * ln * 0.92 + np.array([0, 0.012 * size * ring, 0])
            axes = np.array([ln, size * 0.085 * (1.0 - 0.12 * ring), size * 0.018])
            prims.append(Ellipsoid(PETAL, inst, ctr, axes, rot, part))
            part += 1
    heart = Ellipsoid(
        HEART, inst, base + np.array([0, 0.045 * size, 0]), np.array([0.06, 0.045, 0.06]) * size, np.eye(3), part
    )
    prims.append(heart)
    return prims


PADS = [  # x, z, radius of the lily pads
    (0.15, -0.55, 0.62),
    (1.05, -0.05, 0.42),
    (-0.75, 0.30, 0.46),
    (-1.35, -1.35, 0.55),
    (0.55, 0.95, 0.30),
    (1.75, -1.55, 0.50),
    (-0.25, -2.55, 0.55),
    (-1.75, 0.95, 0.26),
    (0.95, -2.9, 0.45),
    (-2.4, -0.3, 0.38),
    (-1.05, 1.95, 0.50),
]
PINK_FLOWER, WHITE_FLOWER = len(PADS), len(PADS) + 1  # object instance numbers


def build_scene():
    rng = np.random.default_rng(SEED)
    groups = []
    inst = 0
    for i, (x, z, r) in enumerate(PADS):
        y = 0.014 + 0.0035 * i
        disc = Disc(
            PAD,
            inst,
            np.array([x, y, z]),
            r,
            rng.uniform(0, 2 * np.pi),
            np.radians(rng.uniform(9, 14)),
            rng.uniform(0, 2 * np.pi),
        )
        groups.append(Group([disc]))
        inst += 1
    # Two flowers: a big open one on the big pad, a smaller half-closed one on the left pad.
    assert inst == PINK_FLOWER
    groups.append(Group(flower(PINK_FLOWER, 0.22, -0.52, 0.03, 1.25, 1.0, rng)))
    groups.append(Group(flower(WHITE_FLOWER, -0.70, 0.32, 0.03, 0.95, 0.45, rng)))
    inst += 2
    # A stone half out of the water, back left.
    groups.append(
        Group(
            [
                Ellipsoid(
                    STONE,
                    inst,
                    np.array([-2.05, -0.07, -2.35]),
                    np.array([0.55, 0.36, 0.30]),
                    _frame([1.0, 0.08, 0.35]),
                )
            ]
        )
    )
    inst += 1
    # Reeds on the right; one carries a cattail head.
    reeds = []
    for k, (x, z, h, lean) in enumerate(
        [(1.25, 0.65, 0.80, 0.10), (1.42, 0.52, 1.10, -0.06), (1.10, 0.42, 0.62, 0.22)]
    ):
        top = np.array([x + lean * h * 0.6, h, z - 0.06 * h])
        bot = np.array([x, -0.2, z])
        axis = top - bot
        ln = np.linalg.norm(axis)
        reeds.append(Ellipsoid(REED, inst, 0.5 * (top + bot), np.array([ln / 2, 0.018, 0.018]), _frame(axis), k))
        if k == 0:
            ctr = bot + axis * 0.8
            reeds.append(Ellipsoid(CATTAIL, inst, ctr, np.array([0.12, 0.034, 0.034]), _frame(axis), 9))
    groups.append(Group(reeds))
    return groups


def trace(groups, o, d, tmax=None, skip=None, opaque=False, cands=None):
    """Nearest hit of rays o + t d against the primitives (not the water).

    Returns (t, who, prims): the distance (inf where nothing was hit), the index of the primitive
    hit (-1 where none) and the list of all primitives. ``skip`` gives per ray a primitive index
    to ignore (the one the ray starts on); ``opaque`` ignores the thin, translucent petals.
    ``cands`` optionally lists per group the only rays that may hit it.
    """
    n = len(d)
    best = np.full(n, np.inf) if tmax is None else tmax.copy()
    who = np.full(n, -1, dtype=np.int64)
    prims = [p for g in groups for p in g.prims]
    idx = 0
    for gi, g in enumerate(groups):
        # Bounding sphere test over the rays, then only the rays that reach it.
        pre = None if cands is None else cands[gi]
        oo, dd = (o, d) if pre is None else (o[pre], d[pre])
        oc = oo - g.center
        b = np.einsum("ij,ij->i", oc, dd)
        c = np.einsum("ij,ij->i", oc, oc) - g.radius**2
        disc = b * b - c  # d is unit length
        far = -b + np.sqrt(np.maximum(disc, 0.0))
        near = -b - np.sqrt(np.maximum(disc, 0.0))
        bb = best if pre is None else best[pre]
        sel = np.nonzero((disc > 0) & (far > 0) & (near < bb))[0]
        if pre is not None:
            sel = pre[sel]
        if not sel.size:
            idx += len(g.prims)
            continue
        osel, dsel = o[sel], d[sel]
        hitk = None
        if len(g.prims) > 1:
            # The bounding spheres of all members at once: (rays x members) via matrix products.
            b = np.einsum("ij,ij->i", osel, dsel)[:, None] - dsel @ g.pc.T
            c = np.einsum("ij,ij->i", osel, osel)[:, None] - 2.0 * (osel @ g.pc.T) + g.pc2 - g.pr**2
            disc = b * b - c
            hitk = (disc > 0) & (np.sqrt(np.maximum(disc, 0.0)) > b)
        for j, p in enumerate(g.prims):
            if not (opaque and p.cls in THIN):
                s2 = sel if hitk is None else sel[hitk[:, j]]
                if s2.size:
                    t = p.intersect(osel, dsel) if hitk is None else p.intersect(osel[hitk[:, j]], dsel[hitk[:, j]])
                    if skip is not None:
                        t[skip[s2] == idx] = np.inf
                    better = t < best[s2]
                    best[s2[better]] = t[better]
                    who[s2[better]] = idx
            idx += 1
    return best, who, prims


# --------------------------------------------------------------------------------------------
# Camera, sun and sky
# --------------------------------------------------------------------------------------------

CAM_POS = np.array([0.0, 1.30, 3.45])
CAM_TARGET = np.array([0.0, 0.0, 0.85])
VFOV = np.radians(36.0)


def camera_rays(width, height, ss):
    fwd = normalize(CAM_TARGET - CAM_POS)
    right = normalize(np.cross(fwd, [0.0, 1.0, 0.0]))
    up = np.cross(right, fwd)
    th = np.tan(VFOV / 2)
    tw = th * width / height
    w, h = width * ss, height * ss
    xs = ((np.arange(w) + 0.5) / w * 2 - 1) * tw
    ys = (1 - (np.arange(h) + 0.5) / h * 2) * th
    X, Y = np.meshgrid(xs, ys)
    d = fwd + X[..., None] * right + Y[..., None] * up
    return normalize(d.reshape(-1, 3))


def sun_direction(i, n):
    s = i / (n - 1) if n > 1 else 0.5
    az = np.radians(-28.0 + 56.0 * s)  # left to right, behind the lilies (towards -z)
    el = np.radians(30.0 - 12.0 * s)  # and sinking a little
    return np.array([np.sin(az) * np.cos(el), np.sin(el), -np.cos(az) * np.cos(el)])


SUN_RGB = np.array([1.0, 0.95, 0.86]) * 2.1
AMBIENT_RGB = np.array([0.15, 0.17, 0.21])
SUN_RADIUS = np.radians(1.3)  # angular radius used for the soft shadows

# The rim light: fixed, low on the right and behind the lilies, cool; lights edges the camera
# sees at a grazing angle. No ambient of its own (that belongs to the key render, W).
RIM_DIRECTION = normalize(np.array([0.84, 0.09, -0.54]))
RIM_RGB = np.array([0.80, 0.90, 1.0]) * 2.4


def sun_samples(sun, count):
    """count directions spread over the sun's disc (a golden-angle spiral)."""
    a = normalize(np.cross(sun, [0.0, 0.0, 1.0]))
    b = np.cross(sun, a)
    k = np.arange(count) + 0.5
    r = np.sqrt(k / count) * np.tan(SUN_RADIUS)
    ang = k * 2.399963229728653
    return normalize(sun + r[:, None] * (np.cos(ang)[:, None] * a + np.sin(ang)[:, None] * b))


def sky(d, sun):
    """Sky radiance (linear) towards directions d, with the sun's disc and glow."""
    up = np.clip(d[:, 1], 0.0, 1.0)[:, None]
    horizon = np.array([0.92, 0.86, 0.76])
    zenith = np.array([0.42, 0.56, 0.80])
    col = horizon + (zenith - horizon) * np.sqrt(up)
    cosg = np.clip(d @ sun, -1.0, 1.0)
    g = np.arccos(cosg)
    glow = 9.0 * np.exp(-((g / 0.035) ** 2)) + 0.9 * np.exp(-((g / 0.14) ** 2)) + 0.15 * np.exp(-((g / 0.4) ** 2))
    return col + glow[:, None] * np.array([1.0, 0.9, 0.7])


# --------------------------------------------------------------------------------------------
# Geometry pass (static: the camera and the objects do not move)
# --------------------------------------------------------------------------------------------


@dataclass
class Hits:
    """Surface points to shade: class, instance, part, position, normal, painting coordinates."""

    cls: np.ndarray
    inst: np.ndarray
    part: np.ndarray
    pos: np.ndarray
    nrm: np.ndarray
    u: np.ndarray  # painting coordinates (meaning depends on the class)
    v: np.ndarray
    prim: np.ndarray  # index of the primitive (-1: water or nothing)

    def subset(self, sel):
        return Hits(*(a[sel] for a in (self.cls, self.inst, self.part, self.pos, self.nrm, self.u, self.v, self.prim)))


def resolve(o, d, t, who, prims, water=True):
    n = len(d)
    cls = np.full(n, -1, dtype=np.int64)
    inst = np.full(n, -1, dtype=np.int64)
    part = np.zeros(n, dtype=np.int64)
    pos = o + d * np.where(np.isfinite(t), t, 0.0)[:, None]
    nrm = np.zeros((n, 3))
    u = np.zeros(n)
    v = np.zeros(n)
    if water:
        wt = np.where(who < 0)[0]
        cls[wt] = WATER
        nrm[wt, 1] = 1.0
        u[wt], v[wt] = pos[wt, 0], pos[wt, 2]
    for idx, p in enumerate(prims):
        sel = np.nonzero(who == idx)[0]
        if not sel.size:
            continue
        cls[sel], inst[sel] = p.cls, p.inst
        nrm[sel] = p.normal(pos[sel])
        if isinstance(p, Disc):
            u[sel], v[sel] = p.local(pos[sel])
        else:
            part[sel] = p.part
            lu = p.local(pos[sel])
            u[sel], v[sel] = lu[:, 0], lu[:, 1]
    # Face the normals towards the incoming ray (thin petals are seen from both sides).
    flip = np.einsum("ij,ij->i", nrm, d) > 0
    nrm[flip] *= -1
    return Hits(cls, inst, part, pos, nrm, u, v, who.copy())


def geometry(width, height, ss):
    groups = build_scene()
    d = camera_rays(width, height, ss)
    o = np.broadcast_to(CAM_POS, d.shape).copy()
    with np.errstate(divide="ignore"):
        tw = np.where(d[:, 1] < 0, -o[:, 1] / d[:, 1], np.inf)
    t, who, prims = trace(groups, o, d, tw)
    prim_hits = resolve(o, d, t, who, prims)
    # Mirror rays from the water.
    wi = np.nonzero(prim_hits.cls == WATER)[0]
    rd = d[wi].copy()
    rd[:, 1] *= -1
    ro = prim_hits.pos[wi] + np.array([0.0, 1e-4, 0.0])
    rt, rwho, _ = trace(groups, ro, rd)
    refl = resolve(ro, rd, rt, rwho, prims, water=False)
    return groups, d, prim_hits, wi, rd, refl


# --------------------------------------------------------------------------------------------
# W: the lit render
# --------------------------------------------------------------------------------------------


def light(groups, hits, sun, sub, nsamp, colour=SUN_RGB, ambient=AMBIENT_RGB):
    """Sun (or another distant light of the sun's size) + ambient irradiance at the hit points,
    with soft shadows."""
    n = len(hits.cls)
    ndl = hits.nrm @ sun
    # Petals and reeds are thin and let light through: lit from behind, a little less.
    thin = (hits.cls == PETAL) | (hits.cls == REED)
    side = np.where(thin & (ndl < 0), -1.0, 1.0)
    lam = np.clip(ndl * side, 0.0, 1.0) * np.where(side < 0, 0.8, 1.0)
    vis = np.zeros(n)
    todo = np.nonzero((lam > 0) & (hits.cls >= 0))[0]
    if todo.size:
        dirs = sun_samples(sun, nsamp * 4)
        org = hits.pos[todo] + hits.nrm[todo] * (2e-3 * side[todo])[:, None]
        skip = hits.prim[todo]
        # Rays towards any point of the sun's disc that may reach each group (computed once).
        cands = []
        for g in groups:
            oc = org - g.center
            b = oc @ sun
            dist2 = np.einsum("ij,ij->i", oc, oc)
            r = g.radius + np.sqrt(dist2) * np.sin(SUN_RADIUS) * 1.05 + 1e-3
            miss = (b * b - dist2 + r * r < 0) | ((b > 0) & (dist2 > r * r))
            cands.append(np.nonzero(~miss)[0])
        for s in range(nsamp):
            dd = dirs[s * 4 + sub[todo] % 4]
            t, who, prims = trace(groups, org, dd, skip=skip, cands=cands)
            v = (~np.isfinite(t)).astype(F64)
            # Light through a petal is dimmed, not blocked, unless something opaque is behind.
            through = np.isin(who, [i for i, p in enumerate(prims) if p.cls in THIN])
            through = np.nonzero(through)[0]
            if through.size:
                t2, _, _ = trace(groups, org[through], dd[through], skip=skip[through], opaque=True)
                v[through] = PETAL_TRANSMIT * ~np.isfinite(t2)
            vis[todo] += v
        vis /= nsamp
    irr = (lam * vis)[:, None] * colour + ambient
    return irr


def albedo(cls):
    table = np.array([ALBEDO[k] for k in range(len(ALBEDO))] + [(0.0, 0.0, 0.0)])
    return table[cls]


def render_w(geo, sun, width, height, ss, nsamp=4, colour=SUN_RGB, ambient=AMBIENT_RGB, with_sky=True):
    """The plain-material render lit by one distant light ``sun`` (of ``colour``) and
    ``ambient``; ``with_sky``: the water mirrors the sky, else only the lit objects."""
    groups, d, hits, wi, rd, refl = geo
    h, w = height * ss, width * ss
    sub = (np.arange(h)[:, None] % ss * ss + np.arange(w)[None, :] % ss).reshape(-1)
    col = albedo(hits.cls) * light(groups, hits, sun, sub, nsamp, colour, ambient)
    # Water: diffuse under a Fresnel mirror that shows the sky (and sun) or the lit objects.
    lref = sky(rd, sun) if with_sky else np.zeros_like(rd)
    hit = refl.cls >= 0
    if hit.any():
        rh = refl.subset(hit)
        lref[hit] = albedo(rh.cls) * light(groups, rh, sun, sub[wi][hit], 2, colour, ambient)
    cosi = np.clip(-d[wi, 1], 0.0, 1.0)
    fres = 0.03 + 0.97 * (1 - cosi) ** 5
    col[wi] = col[wi] * (1 - fres)[:, None] + lref * fres[:, None]
    img = np.clip(col, 0.0, 1.0).reshape(h, w, 3)
    return downsample(img, ss)


def downsample(img, ss):
    if ss == 1:
        return img
    h, w = img.shape[0] // ss, img.shape[1] // ss
    return img.reshape(h, ss, w, ss, 3).mean(axis=(1, 3))


# --------------------------------------------------------------------------------------------
# T0 and T1: the paintings (static; projected from the camera onto the same geometry)
# --------------------------------------------------------------------------------------------


def paint_objects(hits, lit):
    """Painted colour (linear) of object points for the lit (T1) or the ink (T0) painting."""
    n = len(hits.cls)
    col = np.zeros((n, 3))
    cls, u, v, inst = hits.cls, hits.u, hits.v, hits.inst
    seed = 7 if lit else 70
    # Pads: radial strokes (noise in polar coordinates), lighter rim, vein lines.
    s = cls == PAD
    if s.any():
        r, a = u[s], v[s]
        ins = inst[s].astype(F64)
        strokes = fbm(a * 5.0 + ins * 3.1, r * 2.2 + ins, seed + 1, 3)
        blot = fbm(r * np.cos(a) * 2.0 + ins * 5, r * np.sin(a) * 2.0, seed + 2, 3)
        vein = np.exp(-((((a * 9 / np.pi) % 1 - 0.5) / 0.09) ** 2)) * smoothstep(0.15, 0.5, r)
        if lit:
            deep, light_, rim = rgb(0.30, 0.56, 0.12), rgb(0.66, 0.82, 0.26), rgb(0.86, 0.72, 0.25)
            c = mix(deep, light_, 0.3 + 0.6 * strokes)
            c = mix(c, rgb(0.92, 0.88, 0.38), 0.35 * smoothstep(0.55, 0.8, blot))
            c = mix(c, rim, smoothstep(0.72, 1.0, r) * 0.7)
        else:
            deep, light_ = rgb(0.15, 0.20, 0.21), rgb(0.27, 0.32, 0.33)
            c = mix(deep, light_, smoothstep(0.2, 0.8, strokes * 0.6 + blot * 0.4))
            c = mix(c, rgb(0.12, 0.15, 0.17), smoothstep(0.75, 1.0, r) * 0.6)
            c = c * (1 - 0.08 * vein)[:, None]
        col[s] = c
    # Petals: gradient from the base to the tip, strokes along the petal.
    s = cls == PETAL
    if s.any():
        along, across = u[s], v[s]
        part = hits.part[s].astype(F64)
        white = inst[s] == WHITE_FLOWER
        strokes = fbm(along * 1.4 + part * 7.3, across * 4.0 + part, seed + 3, 3)
        t = smoothstep(-0.6, 1.0, along)
        if lit:
            base = np.where(white[:, None], rgb(0.98, 0.80, 0.62), rgb(0.93, 0.30, 0.52))
            tip = np.where(white[:, None], rgb(1.0, 0.97, 0.90), rgb(1.0, 0.80, 0.86))
            c = mix(base, tip, np.clip(t * 0.8 + 0.35 * (strokes - 0.5), 0, 1))
            c = c * (0.9 + 0.2 * strokes)[:, None]
        else:
            base = np.where(white[:, None], rgb(0.36, 0.36, 0.42), rgb(0.34, 0.27, 0.40))
            tip = np.where(white[:, None], rgb(0.56, 0.56, 0.62), rgb(0.50, 0.45, 0.56))
            c = mix(base, tip, np.clip(t * 0.8 + 0.3 * (strokes - 0.5), 0, 1))
        col[s] = c
    s = cls == HEART
    if s.any():
        n_ = fbm(u[s] * 3, v[s] * 3, seed + 4, 2)
        col[s] = (
            mix(rgb(0.96, 0.62, 0.10), rgb(1.0, 0.90, 0.35), n_)
            if lit
            else mix(rgb(0.30, 0.28, 0.22), rgb(0.42, 0.40, 0.33), n_)
        )
    s = cls == STONE
    if s.any():
        lu = np.stack([u[s], v[s]], axis=1)
        dab = fbm(lu[:, 0] * 3.0, lu[:, 1] * 3.0, seed + 5, 3)
        top = smoothstep(-0.2, 0.9, hits.nrm[s, 1])
        if lit:
            c = mix(rgb(0.58, 0.45, 0.36), rgb(0.90, 0.76, 0.56), 0.5 * top + 0.5 * dab)
        else:
            c = mix(rgb(0.14, 0.14, 0.17), rgb(0.30, 0.30, 0.34), 0.5 * top + 0.5 * dab)
        col[s] = c
    s = cls == REED
    if s.any():
        t = smoothstep(-1.0, 1.0, u[s])
        col[s] = (
            mix(rgb(0.40, 0.55, 0.16), rgb(0.82, 0.80, 0.34), t)
            if lit
            else mix(rgb(0.10, 0.13, 0.12), rgb(0.22, 0.25, 0.25), t)
        )
    s = cls == CATTAIL
    if s.any():
        n_ = fbm(u[s] * 2, v[s] * 2, seed + 6, 2)
        col[s] = (
            mix(rgb(0.48, 0.24, 0.10), rgb(0.70, 0.40, 0.16), n_)
            if lit
            else mix(rgb(0.11, 0.10, 0.11), rgb(0.19, 0.17, 0.18), n_)
        )
    return col


def paint(geo, width, height, ss, lit):
    groups, d, hits, wi, rd, refl = geo
    h, w = height * ss, width * ss
    px = ss * width / 480.0  # pixels (at this resolution) per pixel of the 480-wide frame
    # Screen coordinates in units of the frame height.
    ys, xs = np.mgrid[0:h, 0:w].astype(F64) / h
    seed = 11 if lit else 110
    col = paint_objects(hits, lit).reshape(h, w, 3)

    # --- water ---
    depth = ys  # 0 at the top (far) .. 1 at the bottom (near)
    horiz = fbm(xs * 2.0, ys * 16.0, seed + 1, 3)  # horizontal strokes
    wash = fbm(xs * 2.2, ys * 3.0, seed + 2, 3)
    if lit:
        far, mid, near = rgb(1.0, 0.86, 0.58), rgb(0.36, 0.70, 0.70), rgb(0.10, 0.40, 0.48)
        t = smoothstep(0.0, 0.55, depth + 0.12 * (wash - 0.5))
        wc = mix(far, mid, t)
        wc = mix(wc, near, smoothstep(0.45, 1.05, depth + 0.1 * (horiz - 0.5)))
        wc = mix(wc, rgb(0.95, 0.92, 0.70), 0.30 * smoothstep(0.62, 0.8, horiz) * (1 - t * 0.5))
        wc = mix(wc, rgb(0.12, 0.45, 0.52), 0.25 * smoothstep(0.66, 0.8, 1 - horiz))
        wc = wc * (0.94 + 0.12 * horiz)[..., None]
    else:
        far, near = rgb(0.40, 0.44, 0.52), rgb(0.15, 0.17, 0.24)
        wc = mix(far, near, smoothstep(0.0, 0.95, depth + 0.25 * (wash - 0.5)))
        # Dry-brush ink strokes and lighter, watery gaps.
        wc = mix(wc, rgb(0.10, 0.11, 0.16), 0.45 * smoothstep(0.64, 0.8, horiz))
        wc = mix(wc, rgb(0.62, 0.64, 0.68), 0.25 * smoothstep(0.66, 0.82, 1 - horiz))
    # Painted reflections of the objects: the mirrored object's paint, smeared along the strokes.
    rmask = np.zeros(h * w)
    rcol = np.zeros((h * w, 3))
    rh = refl.cls >= 0
    if rh.any():
        sub = refl.subset(rh)
        rcol[wi[rh]] = paint_objects(sub, lit)
        rmask[wi[rh]] = 1.0
    rmask = rmask.reshape(h, w)
    rcol = rcol.reshape(h, w, 3)
    sm = gaussian_blur(np.dstack([rcol, rmask]), 1.5 * px)
    rb = sm[..., :3] / np.maximum(sm[..., 3:], 1e-6)
    ra = np.clip(sm[..., 3] * (0.55 + 0.5 * horiz), 0, 1) * (0.6 if lit else 0.55)
    wc = mix(wc, rb * (0.75 if lit else 0.7), ra)
    water = (hits.cls == WATER).reshape(h, w)
    col[water] = wc[water]

    # --- contours: ink lines at silhouettes (objects) and lighter ones between petals ---
    key = (hits.inst + 1).reshape(h, w)
    pkey = (hits.inst * 100 + hits.part + 1).reshape(h, w)

    def edges(k):
        e = np.zeros(k.shape)
        e[:, 1:] += k[:, 1:] != k[:, :-1]
        e[:, :-1] += k[:, 1:] != k[:, :-1]
        e[1:, :] += k[1:, :] != k[:-1, :]
        e[:-1, :] += k[1:, :] != k[:-1, :]
        return np.clip(e, 0, 1)

    wob = fbm(xs * 9.0, ys * 9.0, seed + 3, 2)
    line = gaussian_blur(edges(key) * (0.6 + 0.8 * wob), 0.9 * px)
    line = np.clip(line * 2.2, 0, 1)
    pline = np.clip(gaussian_blur(edges(pkey) * (1 - edges(key)), 0.7 * px) * 1.6, 0, 1)
    if lit:
        col = mix(col, col * rgb(0.55, 0.45, 0.50), 0.5 * line + 0.2 * pline)
    else:
        ink = rgb(0.06, 0.07, 0.10)
        col = mix(col, ink, 0.75 * line + 0.45 * pline)

    if lit:
        # Bright, slightly blended brushwork; warm overall glaze.
        col = gaussian_blur(col, 0.85 * px)
        glaze = fbm(xs * 1.2, ys * 1.2, seed + 4, 2)
        col = col * (0.95 + 0.12 * glaze)[..., None] * np.array([1.04, 1.0, 0.93])
    else:
        # Ink wash: soft, pooled edges, granulation and paper.
        soft = gaussian_blur(col, 1.4 * px)
        pool = fbm(xs * 3.0, ys * 3.0, seed + 5, 3)
        col = soft * (0.85 + 0.3 * pool)[..., None]
        paper = fbm(xs * 45.0, ys * 45.0, seed + 6, 1)
        col = col * (0.9825 + 0.035 * paper)[..., None] + 0.015 * rgb(0.80, 0.80, 0.78)
        # Desaturate towards a cool grey.
        lum = col @ np.array([0.2126, 0.7152, 0.0722])
        col = mix(lum[..., None] * np.array([0.92, 0.97, 1.12]), col, 0.55)
    col = np.clip(col, 0.0, 1.0)
    return downsample(col, ss)


def paint_rim(t1, seed=12):
    """The rim light's painting: the lit painting's values in pale, cool silver-blue, with
    long diagonal strokes of its own."""
    h, w = t1.shape[:2]
    ys, xs = np.mgrid[0:h, 0:w].astype(F64) / h
    lum = t1 @ np.array([0.2126, 0.7152, 0.0722])
    strokes = fbm((xs + ys) * 3.0, (xs - ys) * 14.0, seed, 3)
    col = mix(lum[..., None] * np.array([0.60, 0.80, 1.15]), rgb(0.70, 0.85, 1.0), 0.15 + 0.15 * strokes)
    col = col * (0.92 + 0.16 * strokes)[..., None]
    return np.clip(col, 0.0, 1.0)


def paint_mid(t0, t1, seed=13):
    """The half-tone painting between the ink wash and the lit painting: dusky and a little
    violet (not their average: a ramp through it turns the shadows violet before the light)."""
    h, w = t0.shape[:2]
    ys, xs = np.mgrid[0:h, 0:w].astype(F64) / h
    wash = fbm(xs * 2.5, ys * 4.0, seed, 3)
    col = (0.55 * t0 + 0.45 * t1) * np.array([0.98, 0.84, 1.10])
    col = col * (0.92 + 0.16 * wash)[..., None]
    return np.clip(col, 0.0, 1.0)


# --------------------------------------------------------------------------------------------
# Output
# --------------------------------------------------------------------------------------------


def write_image(path, img, fmt, png_filter=0x10):
    import OpenImageIO as oiio

    h, w = img.shape[:2]
    if fmt == "png":
        data = np.round(srgb_encode(img) * 255.0).astype(np.uint8)
        spec = oiio.ImageSpec(w, h, 3, oiio.UINT8)
        spec.attribute("oiio:ColorSpace", "sRGB")
        spec.attribute("png:compressionLevel", 9)
        # One fixed PNG row filter per kind of image (smaller than libpng's adaptive choice
        # here): none for the flat-shaded W, "sub" for the painted T0/T1.
        spec.attribute("png:filter", png_filter)
    else:
        data = np.ascontiguousarray(img, dtype=np.float32)
        spec = oiio.ImageSpec(w, h, 3, oiio.HALF)
        spec.attribute("oiio:ColorSpace", "lin_rec709")
        spec.attribute("compression", "zip")
        spec.attribute("DateTime", "")  # no time stamp: regeneration gives the same bytes
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise RuntimeError(f"cannot create an image writer for {path}: {oiio.geterror()}")
    if not out.open(path, spec):
        raise RuntimeError(f"cannot open {path}: {out.geterror()}")
    if not out.write_image(data):
        raise RuntimeError(f"cannot write {path}: {out.geterror()}")
    out.close()


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--width", type=int, default=480)
    p.add_argument("--height", type=int, default=270)
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--start", type=int, default=1001)
    p.add_argument("--format", choices=("png", "exr"), default="png")
    p.add_argument(
        "--out",
        default=os.path.dirname(os.path.abspath(__file__)),
        help="output folder (default: this script's folder)",
    )
    p.add_argument("--supersample", type=int, default=2, help="rays per pixel along each axis (default 2)")
    p.add_argument("--quiet", action="store_true")
    a = p.parse_args(argv)
    if a.width < 1 or a.height < 1 or a.frames < 1 or a.supersample < 1:
        p.error("--width, --height, --frames and --supersample must be positive")
    return a


def main(argv=None) -> int:
    a = parse_args(argv)
    t_start = time.perf_counter()
    ext = a.format
    dirs = {k: os.path.join(a.out, k) for k in ("T0", "T1", "W", "T1_rim", "W_rim", "Tmid")}
    for dd in dirs.values():
        os.makedirs(dd, exist_ok=True)
    geo = geometry(a.width, a.height, a.supersample)
    t0 = paint(geo, a.width, a.height, a.supersample, lit=False)
    t1 = paint(geo, a.width, a.height, a.supersample, lit=True)
    still = {  # the images that are the same in every frame, and their PNG row filters
        "T0": (t0, 0x10),
        "T1": (t1, 0x10),
        "T1_rim": (paint_rim(t1), 0x10),
        "Tmid": (paint_mid(t0, t1), 0x10),
        "W_rim": (
            render_w(geo, RIM_DIRECTION, a.width, a.height, a.supersample, 4, RIM_RGB, np.zeros(3), with_sky=False),
            0x08,
        ),
    }
    for i in range(a.frames):
        frame = a.start + i
        name = f"lily.{frame:04d}.{ext}"
        w = render_w(geo, sun_direction(i, a.frames), a.width, a.height, a.supersample)
        write_image(os.path.join(dirs["W"], name), w, ext, png_filter=0x08)
        for key, (image, png_filter) in still.items():
            write_image(os.path.join(dirs[key], name), image, ext, png_filter=png_filter)
        if not a.quiet:
            print(f"frame {frame}", file=sys.stderr)
    if not a.quiet:
        print(f"wrote {a.frames} frames x 6 to {a.out} in {time.perf_counter() - t_start:.1f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
