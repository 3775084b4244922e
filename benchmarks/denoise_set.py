"""The denoise benchmark set: seven Cycles scenes at 4, 16 and 64 samples per pixel against 1024.

    python -m benchmarks.denoise_set [--data benchmarks/.data/denoise] [--part tune|report|all]
                                     [--chains NAME,...] [--json out.json]
    python -m benchmarks.denoise_set --temporal     # animated against fixed seed, OIDN against OIDN + temporal

Data: ``python -m benchmarks.denoise_data`` renders it once (``benchmarks/denoise_scenes.py``,
Debian's Blender 3.4; 160x90, frames 1-6). Tuned on ``stilllife``, ``room`` and ``wall`` and the
project's own frames (the ``tune`` part), reported on ``yard``, ``studio``, ``quarry`` and
``cellar`` (``report``), which no setting was chosen on (``quarry`` and ``cellar`` were added
after the settings were fixed, to report on scenes no one had looked at).

Figure: PSNR (dB) of W on the values where T0 and T1 differ (the only values the composite
takes from W), W clamped to [0, 1] as the blend uses it, peak 1, against the 1024-sample W,
over the six frames. Chains run as the pipeline runs them: a WStage per chain, the frames'
linear T0/T1/W as guides, frame numbers as in the files (so ``albedo=``/``normal=`` read the
right frame), raw neighbours for temporal filters, windows stopping at the sequence's ends.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

if __package__ in (None, ""):
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

ROOT = Path(__file__).resolve().parent.parent
DATA = ROOT / "benchmarks" / ".data" / "denoise"
PROJECT = ROOT / "tests" / "data" / "cycles"
PARTS = {"tune": ("stilllife", "room", "wall"), "report": ("yard", "studio", "quarry", "cellar")}
SAMPLES = (4, 16, 64)
SIGMAS_PX = (0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)
#: Chains compared by default (``{aux}``: this case's albedo and normal options).
CHAINS = {
    "oidn": "denoise=method=oidn",
    "oidn+aux": "denoise=method=oidn:{aux}",
    "bilateral": "denoise=method=bilateral",
    "guided": "denoise=method=guided",
    "nlmeans": "denoise=method=nlmeans",
    "tv": "denoise=method=tv",
    "wavelet": "denoise=method=wavelet",
}


def read_frames(folder: Path, layer: str | None = None) -> list[np.ndarray]:
    import OpenImageIO as oiio

    out = []
    for path in sorted(folder.glob("*.exr")):
        inp = oiio.ImageInput.open(str(path))
        if inp is None:
            raise SystemExit(f"{path}: cannot be read: {oiio.geterror()}")
        spec = inp.spec()
        names = list(spec.channelnames)
        if layer is None:
            pick = [
                names.index(c)
                for c in (
                    ("R", "G", "B")
                    if "R" in names
                    else ("ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B")
                )
            ]
        else:
            pick = [i for i, n in enumerate(names) if n.startswith(f"ViewLayer.{layer}.")]
        px = inp.read_image(0, 0, 0, spec.nchannels, oiio.FLOAT)
        inp.close()
        out.append(np.ascontiguousarray(np.asarray(px)[:, :, pick], dtype=np.float32))
    if not out:
        raise SystemExit(f"{folder}: no EXR frames (python -m benchmarks.denoise_data renders them)")
    return out


def load_case(data: Path, scene: str, name: str) -> dict:
    """One case: W of pass ``name`` (``W16a``), its reference, paintings, mask and paths.
    ``project``: the project's own Cycles frames (tests/data/cycles, 16 against 1024 samples
    per pixel, no albedo or normal passes)."""
    folder, ref = data / scene, "W1024a"
    if scene == "project":
        folder, name, ref = PROJECT, "W16", "W1024"
    case = {
        "scene": scene,
        "pass": name,
        "w": read_frames(folder / name),
        "ref": [np.clip(x, 0.0, 1.0) for x in read_frames(folder / ref)],
        "t0": read_frames(folder / "T0"),
        "t1": read_frames(folder / "T1"),
        "w_path": str(folder / name),
    }
    case["frames"] = list(range(1, len(case["w"]) + 1))
    case["mask"] = [np.abs(a - b) > 1e-6 for a, b in zip(case["t0"], case["t1"])]
    # The project's frames have no albedo or normal passes: its "oidn+aux" is OIDN alone.
    case["aux"] = "" if scene == "project" else f"albedo={case['w_path']}:normal={case['w_path']}"
    return case


def psnr(ws: list[np.ndarray], case: dict) -> float:
    se, n = 0.0, 0
    for w, ref, m in zip(ws, case["ref"], case["mask"]):
        d = (np.clip(w, 0.0, 1.0).astype(np.float64) - ref)[m]
        se += float(np.dot(d, d))
        n += d.size
    return float(10 * np.log10(n / se))


def run_chain(text: str, case: dict) -> tuple[list[np.ndarray], float]:
    """The chain on every frame as the pipeline runs it; seconds per frame."""
    from bary_comp import filters
    from bary_comp.filters import FrameContext
    from bary_comp.pipeline.wstage import WStage

    chain = filters.parse(text.format(aux=case["aux"]).rstrip(":"))
    frames = case["frames"]
    ws, t0, t1 = case["w"], case["t0"], case["t1"]
    stage = WStage(
        chain,
        frames,
        lambda f: ws[f - 1],
        lambda f, guides, nbs, neighbour_guides=None: FrameContext(
            frame=f, guides=guides, neighbours=nbs, neighbour_guides=neighbour_guides or {}
        ),
        lambda f: {"t0": t0[f - 1], "t1": t1[f - 1], "w": ws[f - 1]},
    )
    t = time.perf_counter()
    out = [stage(f) for f in frames]
    return out, (time.perf_counter() - t) / len(frames)


def best_gaussian(case: dict) -> tuple[float, float]:
    """(dB, sigma_px) of the best plain Gaussian blur for this case, sigma 0.3-1.0 px."""
    return max((psnr(run_chain(f"blur=sigma_px={s}", case)[0], case), s) for s in SIGMAS_PX)


def cases(data: Path, part: str, seeds: str = "a") -> list[tuple[str, str]]:
    """The cases of a part; ``tune`` also has the project's own frames (``project``)."""
    scenes = PARTS["tune"] + PARTS["report"] if part == "all" else PARTS[part]
    found = [
        (scene, f"W{n}{s}") for scene in scenes for s in seeds for n in SAMPLES if (data / scene / f"W{n}{s}").is_dir()
    ]
    return found + ([("project", "W16")] if part in ("tune", "all") and "a" in seeds else [])


#: The temporal comparison: OIDN alone, then with the temporal stage, then a plain mean of
#: three OIDN frames (no motion compensation, no test: the figure the issue quoted).
TEMPORAL = {
    "oidn": "denoise",
    "oidn,denoise_temporal": "denoise,denoise_temporal",
    "oidn,denoise_temporal r2": "denoise,denoise_temporal=radius_frames=2",
    "oidn,plain mean of 3": "denoise,temporal=radius_frames=1:kind=box",
    "denoise_temporal alone": "denoise_temporal",
}
#: Scenes of the temporal comparison: the light moving a tenth as far (as in a shot), then the
#: plain scenes, whose light crosses the scene in six frames.
TEMPORAL_SCENES = ("stilllife-slow", "studio-slow", "stilllife", "room", "wall", "yard", "studio")


def temporal(data: Path, rows: list) -> None:
    print(f"{'case':<22} " + " ".join(f"{c[:24]:>24}" for c in TEMPORAL))
    for scene in TEMPORAL_SCENES:
        for name in ("W4a", "W4f", "W16a", "W16f"):
            if not (data / scene / name).is_dir():
                continue
            case = load_case(data, scene, name)
            got = {label: psnr(run_chain(text, case)[0], case) for label, text in TEMPORAL.items()}
            rows.append({"scene": scene, "pass": name, **got})
            base = got["oidn"]
            marks = " ".join(f"{v:24.2f}" if k == "oidn" else f"{v:17.2f} ({v - base:+.2f})" for k, v in got.items())
            print(f"{scene + '/' + name:<22} {marks}", flush=True)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", type=Path, default=DATA)
    ap.add_argument("--part", choices=("tune", "report", "all"), default="all")
    ap.add_argument("--chains", default=",".join(CHAINS), help="names of CHAINS, or filtergraphs")
    ap.add_argument("--temporal", action="store_true", help="the temporal comparison instead")
    ap.add_argument("--json", type=Path)
    args = ap.parse_args(argv)
    chains = {c: CHAINS.get(c, c) for c in args.chains.split(",")}
    rows: list[dict] = []
    if args.temporal:
        temporal(args.data, rows)
        if args.json:
            args.json.write_text(json.dumps(rows, indent=1))
        return 0
    print(f"{'case':<18} {'raw':>6} {'gauss':>6} {'(px)':>4} " + " ".join(f"{c[:12]:>12}" for c in chains))
    for scene, name in cases(args.data, args.part):
        case = load_case(args.data, scene, name)
        raw = psnr(case["w"], case)
        gdb, gs = best_gaussian(case)
        got = {}
        for label, text in chains.items():
            out, secs = run_chain(text, case)
            got[label] = psnr(out, case)
        rows.append({"scene": scene, "pass": name, "raw": raw, "gaussian": gdb, "gaussian_px": gs, **got})
        marks = " ".join(f"{v:11.2f}{'*' if v <= gdb else ' '}" for v in got.values())
        print(f"{scene + '/' + name:<18} {raw:6.2f} {gdb:6.2f} {gs:4.1f} {marks}", flush=True)
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
