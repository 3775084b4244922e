"""Check the peers' outputs against numpy on a small set, so the timings compare working commands.

The reference blends exactly what each peer blends: the stored values (display-encoded for PNG
inputs, scene-linear for EXR inputs), ``T0 + W * (T1 - T0)``; for EXR -> PNG/mp4 the result is then
sRGB-encoded. Tolerances: 2 code values of 8-bit output (ffmpeg's 8-bit maskedmerge divides by 256,
zscale's sRGB curve is approximate), 2 codes of the input depth for PNG -> EXR, 2e-3 for EXR -> EXR
(half). For mp4 the first frame's PSNR against numpy must be within 1 dB of what the same x264
settings give when they encode the numpy reference itself (grain + 4:2:0 caps it near 32 dB here).

    python -m benchmarks.verify [--only exr-exr,png-png] [--tools ffmpeg,oiiotool]
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

if __package__ in (None, ""):  # `python benchmarks/verify.py`
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from benchmarks import data, peers  # noqa: E402
from benchmarks.measure import run  # noqa: E402

VERIFY_SIZE = (320, 180, 2)  # width, height, frames


def read(path) -> np.ndarray:
    import OpenImageIO as oiio

    buf = oiio.ImageBuf(str(path))
    px = buf.get_pixels(oiio.FLOAT)
    if px is None or buf.has_error:
        raise RuntimeError(f"cannot read {path}: {buf.geterror()}")
    return px


def srgb_encode(lin: np.ndarray) -> np.ndarray:
    lin = np.clip(lin, 0.0, 1.0)
    return np.where(lin <= 0.0031308, lin * 12.92, 1.055 * lin ** (1 / 2.4) - 0.055)


def reference(s: data.SeqSet, out: str, frame: int) -> np.ndarray:
    t0, t1, w = (read(s.path(q, frame)).astype(np.float64) for q in ("T0", "T1", "W"))
    c = t0 + w * (t1 - t0)
    if out != "exr":
        c = c[..., :3]
        if peers.is_exr(s.fmt):
            c = srgb_encode(c)
    return c


def _x264_roundtrip(rgb: np.ndarray) -> np.ndarray:
    """Encode one RGB frame with the benchmark's x264 settings (BT.709) and decode it again."""
    import io

    import av
    from av.video.reformatter import Colorspace

    bio = io.BytesIO()
    with av.open(bio, "w", format="mp4") as cont:
        st = cont.add_stream("libx264", rate=peers.FPS)
        st.width, st.height, st.pix_fmt = rgb.shape[1], rgb.shape[0], peers.X264["pix_fmt"]
        st.options = {"crf": peers.X264["crf"], "preset": peers.X264["preset"]}
        u8 = np.round(np.clip(rgb, 0, 1) * 255).astype(np.uint8)
        f = av.VideoFrame.from_ndarray(u8, format="rgb24")
        f = f.reformat(format="yuv420p", src_colorspace=Colorspace.ITU709, dst_colorspace=Colorspace.ITU709)
        for pk in st.encode(f):
            cont.mux(pk)
        for pk in st.encode():
            cont.mux(pk)
    bio.seek(0)
    with av.open(bio) as cont:
        return _decode_first(cont)


def _decode_first(cont) -> np.ndarray:
    from av.video.reformatter import Colorspace

    for f in cont.decode(video=0):
        f = f.reformat(format="rgb24", src_colorspace=Colorspace.ITU709, dst_colorspace=Colorspace.ITU709)
        return f.to_ndarray().astype(np.float64) / 255.0
    raise RuntimeError("no frame in the mp4")


def _psnr(a, b) -> float:
    return float(10 * np.log10(1.0 / max(float(np.mean((a - b) ** 2)), 1e-12)))


def first_output(cmd: peers.Cmd, out: str, frame: int) -> np.ndarray:
    if out == "mp4":
        import av

        with av.open(str(cmd.output / "c.mp4")) as cont:
            return _decode_first(cont)
    return read(cmd.output / f"c.{frame:04d}.{out}").astype(np.float64)


def check(s: data.SeqSet, out: str, cmd: peers.Cmd) -> dict:
    frame = s.frame_range[0]
    ref, got = reference(s, out, frame), first_output(cmd, out, frame)
    if got.shape != ref.shape:
        return {"ok": False, "detail": f"shape {got.shape} vs reference {ref.shape}"}
    diff = np.abs(got - ref)
    if out == "mp4":
        ref = np.clip(ref, 0, 1)
        psnr, ceiling = _psnr(got, ref), _psnr(_x264_roundtrip(ref), ref)
        return {"ok": psnr >= ceiling - 1.0, "detail": f"PSNR {psnr:.1f} dB vs numpy (x264 of numpy: {ceiling:.1f} dB)"}
    if out == "png":
        codes = float(diff.max() * 255)
        ok = codes <= 2.0 + 1e-3
        share = float(np.mean(np.round(diff * 255) >= 1))
        return {"ok": ok, "detail": f"max {codes:.2f} code values off, {share:.1%} of samples off by >= 1"}
    tol = {"exr": 2e-3, "exrtiled": 2e-3, "png": 2 / 255, "png16": 2 / 65535 + 1e-3}[s.fmt]  # + half rounding
    err = float(diff.max())
    return {"ok": err <= tol, "detail": f"max abs error {err:.2e} (tolerance {tol:.1e})"}


def verify(jobs, tools=("ffmpeg", "oiiotool"), *, root=data.DEFAULT_ROOT, size=VERIFY_SIZE, log=print) -> dict:
    """{job: {tool: {"ok": bool, "detail": str}}} on a small set (size = width, height, frames)."""
    w, h, n = size
    needed = sorted({peers.split_job(j)[0] for j in jobs})
    sets = data.ensure(needed, width=w, height=h, frames=n, root=root, log=log)
    results: dict = {}
    st = peers.Settings()
    for job in jobs:
        i, o = peers.split_job(job)
        for tool in tools:
            outdir = Path(tempfile.mkdtemp(prefix=f"verify-{tool}-{job}-", dir=root))
            try:
                cmd = peers.build(tool, sets[i], o, outdir, st)
                if cmd is None:
                    results.setdefault(job, {})[tool] = {"ok": None, "detail": peers.why_not(tool, o)}
                    continue
                r = run(cmd.argv)
                if not r.ok:
                    res = {"ok": False, "detail": f"rc={r.rc}: {r.stderr_tail.strip()[-300:]}"}
                else:
                    try:
                        res = check(sets[i], o, cmd)
                    except Exception as e:  # noqa: BLE001 - report, don't crash the run
                        res = {"ok": False, "detail": f"check failed: {e}"}
                results.setdefault(job, {})[tool] = res
                mark = {True: "ok  ", False: "FAIL", None: "n/a "}[res["ok"]]
                log(f"  verify {job:<11} {tool:<10} {mark} {res['detail']}")
            finally:
                shutil.rmtree(outdir, ignore_errors=True)
    return results


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description="verify the peers against numpy on a small set")
    ap.add_argument("--only", default=",".join(peers.JOBS))
    ap.add_argument("--tools", default="ffmpeg,oiiotool")
    ap.add_argument("--size", default="x".join(map(str, VERIFY_SIZE)), help="WxHxFRAMES (default %(default)s)")
    a = ap.parse_args(argv)
    peers.ensure_installed()
    size = tuple(int(x) for x in a.size.split("x"))
    res = verify(a.only.split(","), a.tools.split(","), size=size)
    bad = [(j, t) for j, d in res.items() for t, r in d.items() if r["ok"] is False]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
