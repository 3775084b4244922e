"""Command lines for the tools compared, one job (input format -> output format) at a time.

Jobs are named ``<in>-<out>``: ``in`` one of exr, exrtiled, png, png16 (see data.py), ``out`` one
of exr (half ZIP), png (8-bit RGB), mp4 (H.264 crf 18, preset medium, yuv420p). The default jobs
are every pair of exr, png, png16 with an output, and exrtiled-exr.

    bary-comp  the tool, with its defaults
    floor      benchmarks/floor.py: the same reads and writes, no blend
    ffmpeg     maskedmerge on planar RGB (a peer: it blends the values it is given, in display
               encoding for PNG inputs, scene-linear for EXR inputs; for EXR -> PNG/mp4 zscale
               encodes to sRGB after the blend)
    oiiotool   W T1 T0 --sub T0 --mad  (= W*(T1-T0) + T0); no video output, so no mp4 jobs

A builder returns ``Cmd`` or ``None`` when the tool cannot do the job; ``why_not`` says why.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from benchmarks.data import SeqSet

HERE = Path(__file__).resolve().parent
IN_FORMATS = ("exr", "png", "png16", "exrtiled")
OUT_FORMATS = ("exr", "png", "mp4")
JOBS = tuple(f"{i}-{o}" for i in IN_FORMATS[:3] for o in OUT_FORMATS) + ("exrtiled-exr",)
TOOLS = ("bary-comp", "floor", "ffmpeg", "oiiotool")
FPS = 24
X264 = {"crf": "18", "preset": "medium", "pix_fmt": "yuv420p"}
# bary-comp's PNG defaults (bary_comp/pipeline/output.py): zlib level 1, SUB prediction (libpng's
# PNG_FILTER_SUB = 16, passed as OIIO's "png:filter"). Every tool writes PNG with these by default.
BARY_PNG_LEVEL = 1
BARY_PNG_FILTER = 16
FFMPEG_PRED = {
    0: "none",
    8: "none",
    1: "sub",
    16: "sub",
    2: "up",
    32: "up",
    3: "avg",
    64: "avg",
    4: "paeth",
    128: "paeth",
}


@dataclass
class Cmd:
    tool: str
    argv: list[str]
    output: Path  # file (mp4) or directory holding the frames
    env: dict | None = None
    note: str = ""


@dataclass
class Settings:
    png_level: int = BARY_PNG_LEVEL  # zlib level of PNG output, for every tool
    png_filter: int = BARY_PNG_FILTER  # libpng filter flags (bary-comp's is fixed: SUB)
    jobs: int | None = None  # bary-comp --jobs
    bary_args: list[str] = field(default_factory=list)
    threads: int = 2  # floor's frame threads


def is_exr(fmt: str) -> bool:
    return fmt in ("exr", "exrtiled")


def split_job(job: str) -> tuple[str, str]:
    i, o = job.split("-")
    if i not in IN_FORMATS or o not in OUT_FORMATS:
        raise ValueError(f"unknown job {job!r}; jobs are {', '.join(JOBS)}")
    return i, o


def out_target(outdir: Path, out: str) -> str:
    return str(outdir / "c.mp4") if out == "mp4" else str(outdir / f"c.####.{out}")


def bary_comp_argv0() -> list[str]:
    """``bary-comp`` on PATH or beside this interpreter, else ``python -m bary_comp``."""
    beside = Path(sys.executable).with_name("bary-comp")
    if beside.exists():
        return [str(beside)]
    found = shutil.which("bary-comp")
    return [found] if found else [sys.executable, "-m", "bary_comp"]


# --------------------------------------------------------------------------------------------


def bary_comp(s: SeqSet, out: str, outdir: Path, st: Settings) -> Cmd:
    argv = bary_comp_argv0() + [f"{s.dir('T0')}/", f"{s.dir('T1')}/", f"{s.dir('W')}/"]
    argv += ["-o", out_target(outdir, out), "--overwrite", "--quiet"]
    if out == "png" and st.png_level != BARY_PNG_LEVEL:
        argv += ["--png-compression", str(st.png_level)]
    if st.jobs is not None:
        argv += ["--jobs", str(st.jobs)]
    argv += st.bary_args
    return Cmd("bary-comp", argv, outdir)


def floor(s: SeqSet, out: str, outdir: Path, st: Settings) -> Cmd:
    argv = [sys.executable, str(HERE / "floor.py"), str(s.dir("T0")), str(s.dir("T1")), str(s.dir("W"))]
    argv += ["-o", out_target(outdir, out), "--threads", str(st.threads)]
    argv += ["--png-level", str(st.png_level), "--png-filter", str(st.png_filter)]
    return Cmd("floor", argv, outdir)


def ffmpeg(s: SeqSet, out: str, outdir: Path, st: Settings) -> Cmd | None:
    exe = shutil.which("ffmpeg")
    if not exe:
        return None
    argv = [exe, "-hide_banner", "-nostdin", "-loglevel", "error", "-y"]
    for seq in ("T0", "T1", "W"):
        argv += ["-start_number", str(s.frame_range[0]), "-framerate", str(FPS), "-i", s.printf(seq)]
    # planar RGB so that the mask applies per channel; alpha kept for EXR -> EXR
    float_work = "gbrapf32le" if out == "exr" else "gbrpf32le"
    work = {"exr": float_work, "exrtiled": float_work, "png": "gbrp", "png16": "gbrp16le"}[s.fmt]
    graph = f"[0]format={work}[a];[1]format={work}[b];[2]format={work}[m];[a][b][m]maskedmerge"
    if is_exr(s.fmt) and out != "exr":
        # scene-linear -> sRGB after the blend; zscale converts straight to 8 bits (swscale's
        # float -> 8-bit conversion is biased by about +0.4 code values)
        graph += ",zscale=tin=linear:t=iec61966-2-1:dither=none,format=gbrp"
    elif s.fmt == "png16" and out != "exr":
        graph += ",zscale=dither=none,format=gbrp"  # 16 -> 8 bits, rounded, undithered
    if out == "exr":
        enc = ["-c:v", "exr", "-format", "half", "-compression", "zip16"]
    elif out == "png":
        graph += ",format=rgb24"
        pred = FFMPEG_PRED.get(st.png_filter, "mixed")  # several filters: per-row choice
        enc = ["-c:v", "png", "-pred", pred, "-compression_level", str(st.png_level)]
    else:  # mp4
        graph += ",scale=out_color_matrix=bt709:out_range=tv,format=yuv420p"
        enc = ["-c:v", "libx264", "-crf", X264["crf"], "-preset", X264["preset"], "-pix_fmt", X264["pix_fmt"]]
        enc += ["-colorspace", "bt709"]
    argv += ["-filter_complex", graph] + enc
    if out == "mp4":
        argv += [out_target(outdir, out)]
    else:
        argv += ["-start_number", str(s.frame_range[0]), str(outdir / f"c.%04d.{out}")]
    return Cmd("ffmpeg", argv, outdir, note="display-space blend for PNG inputs (no linearisation)")


def oiiotool(s: SeqSet, out: str, outdir: Path, st: Settings) -> Cmd | None:
    exe = shutil.which("oiiotool")
    if not exe or out == "mp4":
        return None
    a, b = s.frame_range
    w, t1, t0 = s.hashes("W"), s.hashes("T1"), s.hashes("T0")
    argv = [exe, "--frames", f"{a}-{b}", w, t1, t0, "--sub", t0, "--mad"]
    if out == "exr":
        argv += ["-d", "half", "--compression", "zip"]
    else:  # png 8-bit RGB
        if is_exr(s.fmt):
            argv += ["--ch", "R,G,B", "--colorconvert", "linear", "sRGB"]
        argv += ["--attrib", "png:compressionLevel", str(st.png_level), "--attrib", "png:filter", str(st.png_filter)]
        argv += ["-d", "uint8"]
    argv += ["-o", str(outdir / f"c.#.{out}")]
    return Cmd("oiiotool", argv, outdir)


BUILDERS = {"bary-comp": bary_comp, "floor": floor, "ffmpeg": ffmpeg, "oiiotool": oiiotool}


def build(tool: str, s: SeqSet, out: str, outdir: Path, st: Settings) -> Cmd | None:
    return BUILDERS[tool](s, out, outdir, st)


def why_not(tool: str, out: str) -> str:
    if tool == "oiiotool" and out == "mp4":
        return "N/A: oiiotool writes no video"
    if not shutil.which(tool):
        return f"N/A: {tool} not installed ({install_hint()})"
    return "N/A"


# --------------------------------------------------------------------------------------------


APT = {"ffmpeg": "ffmpeg", "oiiotool": "openimageio-tools"}


def install_hint() -> str:
    return "apt-get install -y " + " ".join(APT.values())


def ensure_installed(tools=("ffmpeg", "oiiotool"), log=print) -> None:
    """apt-get install the missing peers when running as root; otherwise say how."""
    missing = [APT[t] for t in tools if t in APT and not shutil.which(t)]
    if not missing:
        return
    if os.geteuid() != 0 or not shutil.which("apt-get"):
        log(f"missing {', '.join(missing)}: install with `sudo apt-get install -y {' '.join(missing)}`")
        return
    log(f"installing {', '.join(missing)} with apt-get ...")
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    subprocess.run(["apt-get", "update", "-qq"], env=env, check=False)
    subprocess.run(["apt-get", "install", "-y", "-qq", *missing], env=env, check=False)


def versions() -> dict[str, str]:
    v = {}
    for tool, args in (("ffmpeg", ["-version"]), ("oiiotool", ["--version"])):
        exe = shutil.which(tool)
        if exe:
            r = subprocess.run([exe, *args], capture_output=True, text=True)
            v[tool] = (r.stdout.splitlines() or [""])[0].strip()
    try:
        import OpenImageIO as oiio

        v["OpenImageIO (python)"] = oiio.__version__
    except ImportError:
        pass
    try:
        import av

        v["PyAV"] = av.__version__
    except ImportError:
        pass
    import numpy

    v["numpy"] = numpy.__version__
    v["python"] = sys.version.split()[0]
    return v
