"""`ssilvb stress`: adversarial depth, colour, sizes and settings through the real effect, checking
invariants on every output.

Invariants: every output finite; AO in [0, 1]; indirect light >= 0 and at most the brightest (finite, clamped)
input colour in linear light; the run finishes within the case's time limit; two runs of the same case are
bit-identical. A failing case is shrunk (smaller frames, while it still fails) and written to disk as a capture
plus the settings that reproduce it.
"""
from __future__ import annotations

import json
import math
import time
import zlib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..capture import Capture, synth, write_capture
from ..errors import HarnessError
from ..gpu import Device
from ..run import DEFAULT_EFFECT, run_effect

FAR_STANDARD = {"RESHADE_DEPTH_INPUT_IS_REVERSED": 0}


@dataclass
class Case:
    name: str
    width: int
    height: int
    depth: str = "scene"          # how the depth field is made (see _depth)
    colour: str = "scene"         # how the colour is made (see _colour)
    convention: str = "reversed"
    defines: dict = field(default_factory=dict)
    uniforms: dict = field(default_factory=dict)
    near: float = 0.1
    far: float = 100.0
    fov: float = 60.0
    time_limit_s: float = 60.0

    def resized(self, w: int, h: int) -> Case:
        return Case(**{**self.__dict__, "width": w, "height": h, "name": f"{self.name}@{w}x{h}"})


def _depth(case: Case, rng) -> tuple[np.ndarray, dict, np.ndarray]:
    """(raw depth, ReShade settings, colour) for a case."""
    w, h = case.width, case.height
    colour, raw, _, settings, _ = synth.make("demo-room", w, h, case.fov, case.convention, case.near, case.far)
    kind = case.depth
    if kind == "scene":
        pass
    elif kind == "zero":
        raw = np.zeros((h, w), np.float32)
    elif kind == "one":
        raw = np.ones((h, w), np.float32)
    elif kind == "far-filtered":
        raw = np.full((h, w), 0.99999994, np.float32)
        settings = {**settings, **FAR_STANDARD}
    elif kind == "special":  # NaN, infinities, negative and > 1 values scattered over a scene
        raw = raw.copy()
        vals = np.array([np.nan, np.inf, -np.inf, -0.5, 1.5, 1e30, -1e-30], np.float32)
        idx = rng.integers(0, raw.size, size=max(1, raw.size // 8))
        raw.ravel()[idx] = vals[rng.integers(0, len(vals), idx.size)]
    elif kind == "quantised16":
        raw = (np.round(raw.astype(np.float64) * 65535) / 65535).astype(np.float32)
    elif kind == "quantised24":
        raw = (np.round(raw.astype(np.float64) * 16777215) / 16777215).astype(np.float32)
    elif kind == "checkerboard":
        yy, xx = np.mgrid[0:h, 0:w]
        raw = np.where((xx + yy) % 2 == 0, 0.05, 0.95).astype(np.float32)
    elif kind == "noise":
        raw = rng.random((h, w), dtype=np.float32)
    elif kind == "grazing":
        n = synth._unit((0, math.cos(math.radians(1.0)), -math.sin(math.radians(1.0))))
        hit = synth.raycast([synth.Plane(n, float(np.dot(n, (0, -0.5, 0))))], w, h, case.fov)
        raw, settings = synth.encode_depth(hit.z, case.near, case.far, case.convention)
    else:
        raise HarnessError(f"unknown depth kind {kind!r}")
    return np.asarray(raw, np.float32), settings, colour


def _colour(case: Case, colour: np.ndarray, rng) -> np.ndarray:
    kind = case.colour
    if kind == "scene":
        return colour
    if kind == "zeros":
        return np.zeros_like(colour)
    if kind == "hdr":
        return (colour * 60000.0).astype(np.float32)
    if kind == "special":
        c = colour.copy()
        idx = rng.integers(0, c.size, size=max(1, c.size // 10))
        c.ravel()[idx] = np.array([np.nan, np.inf, -np.inf, -1.0], np.float32)[rng.integers(0, 4, idx.size)]
        return c
    raise HarnessError(f"unknown colour kind {kind!r}")


def make_capture(case: Case) -> Capture:
    rng = np.random.default_rng(zlib.crc32(case.name.split("@")[0].encode()))
    raw, settings, colour = _depth(case, rng)
    colour = _colour(case, colour, rng)
    camera = {"fov_y_degrees": case.fov, "near": case.near, "far": case.far}
    return Capture(case.name, Path(f"<stress {case.name}>"), case.width, case.height, camera, settings, "srgb",
                   colour, raw)


CHECKS = {"n": 0}  # invariant checks made, for the summary


def check(case: Case, dev: Device, effect=DEFAULT_EFFECT) -> list[str]:
    """The invariants a case breaks (empty when it passes)."""
    cap = make_capture(case)
    problems = []
    runs = []
    for _ in range(2):
        t0 = time.perf_counter()
        try:
            res = run_effect(cap, effect, None, case.defines, case.uniforms, dev, repeat=1, warmup=0)
        except HarnessError as e:
            return [f"run failed: {e}"]
        dt = time.perf_counter() - t0
        CHECKS["n"] += 1
        if dt > case.time_limit_s:
            problems.append(f"took {dt:.1f} s, limit {case.time_limit_s:.0f} s")
        runs.append(res)
    first = runs[0]
    out = first.outputs
    for name, data in out.items():
        CHECKS["n"] += 2
        if not np.isfinite(data).all():
            problems.append(f"{name}: {int((~np.isfinite(data)).sum())} non-finite values")
        if not np.array_equal(data, runs[1].outputs[name], equal_nan=True):
            problems.append(f"{name}: two runs differ")
    finite = np.where(np.isfinite(cap.colour), cap.colour, 0)
    lmax = float(((np.clip(finite, 0, 1).max() + 0.055) / 1.055) ** 2.4)
    # The results the effect declares, before and after the denoiser.
    for prefix in ("noisy_", ""):
        ao, gi = first.result(prefix + "ao"), first.result(prefix + "indirect")
        if ao is not None:
            CHECKS["n"] += 1
            if np.nanmin(ao) < 0 or np.nanmax(ao) > 1.0 + 1e-3:
                problems.append(f"{prefix}ao: outside [0, 1] ({np.nanmin(ao):.4f} to {np.nanmax(ao):.4f})")
        if gi is not None:
            CHECKS["n"] += 2
            if np.nanmin(gi) < 0:
                problems.append(f"{prefix}indirect: negative ({np.nanmin(gi):.4g})")
            if np.nanmax(gi) > lmax * 1.001 + 1e-6:
                problems.append(f"{prefix}indirect: {np.nanmax(gi):.4g} above the bound {lmax:.4g}")
    return problems


def quick_cases() -> list[Case]:
    s = (48, 27)
    return [
        Case("scene", *s), Case("depth-zero", *s, depth="zero"), Case("depth-one", *s, depth="one"),
        Case("depth-far-filtered", *s, depth="far-filtered"), Case("depth-special", *s, depth="special"),
        Case("depth-quantised16", *s, depth="quantised16", convention="standard"),
        Case("depth-checkerboard", *s, depth="checkerboard"), Case("depth-noise", *s, depth="noise"),
        Case("depth-grazing", *s, depth="grazing"),
        Case("near-0.01-far-1e6", *s, near=0.01, far=1e6, convention="reversed-infinite"),
        Case("logarithmic", *s, convention="logarithmic"), Case("upside-down", *s, convention="upside-down"),
        Case("size-1x1", 1, 1), Case("size-1x7", 1, 7), Case("size-3x3", 3, 3), Case("size-17x5", 17, 5),
        Case("fov-5", *s, fov=5.0), Case("fov-170", *s, fov=170.0),
        Case("radius-min", *s, uniforms={"SSILVB_Radius": "0.05"}),
        Case("radius-max", *s, uniforms={"SSILVB_Radius": "50"}),
        Case("thickness-min", *s, uniforms={"SSILVB_Thickness": "0.001"}),
        Case("thickness-max", *s, uniforms={"SSILVB_Thickness": "10"}),
        Case("continuity-max", *s, uniforms={"SSILVB_Continuity": "8"}),
        Case("colour-zeros", *s, colour="zeros"), Case("colour-hdr", *s, colour="hdr"),
        Case("colour-special", *s, colour="special"),
        Case("features-3-half", *s, defines={"SSILVB_FEATURES": "3", "SSILVB_HALF_RES": "1"}),
        Case("features-0", *s, defines={"SSILVB_FEATURES": "0"}),
        Case("ultra-custom-max", *s, uniforms={"SSILVB_Quality": "4", "SSILVB_CustomSlices": "16",
                                               "SSILVB_CustomSteps": "32", "SSILVB_CustomFarSteps": "32"}),
        Case("indirect-radius-max", *s, uniforms={"SSILVB_IndirectRadius": "50"}),
        Case("indirect-radius-below-radius", *s, uniforms={"SSILVB_IndirectRadius": "0.05"}),
        Case("composite-classic", *s, uniforms={"SSILVB_Composite": "1"}),
        Case("ambient-level-0-game-ao-1", *s, uniforms={"SSILVB_AmbientLevelSource": "3", "SSILVB_AmbientLevel": "0",
                                                        "SSILVB_GameAO": "1", "SSILVB_Albedo": "0.95"}),
        Case("ambient-level-max-hdr", *s, colour="hdr", uniforms={"SSILVB_AmbientLevelSource": "3",
                                                                   "SSILVB_AmbientLevel": "10"}),
    ]


def full_cases() -> list[Case]:
    cases = quick_cases()
    s = (160, 90)
    for kind in ("zero", "one", "far-filtered", "special", "quantised16", "quantised24", "checkerboard", "noise",
                 "grazing"):
        for conv in synth.CONVENTIONS:
            cases.append(Case(f"depth-{kind}-{conv}", *s, depth=kind, convention=conv))
    for fov in (5.0, 20.0, 60.0, 120.0, 170.0):
        for radius in ("0.05", "1.5", "50"):
            for thickness in ("0.001", "0.25", "10"):
                cases.append(Case(f"fov{fov:g}-r{radius}-t{thickness}", *s, fov=fov,
                                  uniforms={"SSILVB_Radius": radius, "SSILVB_Thickness": thickness}))
    for continuity in ("0", "8"):
        for depth in ("grazing", "noise", "checkerboard"):
            cases.append(Case(f"continuity{continuity}-{depth}", *s, depth=depth,
                              uniforms={"SSILVB_Continuity": continuity}))
    for mode in ("1", "2", "3"):  # a horizontal field of view, at the extremes of the slider
        for fov in ("5", "170"):
            cases.append(Case(f"fovinput{mode}-fov{fov}", *s, uniforms={"SSILVB_FovInput": mode, "SSILVB_FovY": fov}))
    for near, start, end in (("10", "0", "0"), ("0", "0", "0.001"), ("0", "5", "5"), ("0.5", "2", "1")):
        cases.append(Case(f"range-near{near}-fade{start}-{end}", *s, depth="special", colour="special",
                          uniforms={"SSILVB_NearExclude": near, "SSILVB_FadeStart": start, "SSILVB_FadeEnd": end}))
    for composite in ("0", "1"):
        for kind in ("zeros", "hdr", "special"):
            for level in ("frame", "0", "10"):
                u = {"SSILVB_Composite": composite}
                if level != "frame":
                    u.update({"SSILVB_AmbientLevelSource": "3", "SSILVB_AmbientLevel": level})
                cases.append(Case(f"composite{composite}-colour-{kind}-ambient-{level}", *s, colour=kind, uniforms=u))
    for q in range(5):
        for features in range(4):
            for half in (0, 1):
                cases.append(Case(f"q{q}-f{features}-h{half}", *s, defines={"SSILVB_FEATURES": str(features),
                                                                              "SSILVB_HALF_RES": str(half)},
                                  uniforms={"SSILVB_Quality": str(q)}))
    for variant in ({"_SSILVB_THICKNESS_MODEL": "0"}, {"_SSILVB_THICKNESS_MODEL": "1"}, {"SSILVB_DEPTH_MIPS": "1"},
                    {"_SSILVB_VISIBILITY": "1"}, {"_SSILVB_VISIBILITY": "2"}):
        name = "-".join(f"{k.lstrip('_')[7:].lower()}{v}" for k, v in variant.items())
        cases.append(Case(f"variant-{name}-special", *s, depth="special", colour="special", defines=variant))
    for w, h in ((1, 1), (1, 64), (64, 1), (2, 2), (3, 3), (7, 5), (33, 17), (127, 65)):
        cases.append(Case(f"size-{w}x{h}-special", w, h, depth="special"))
    cases.append(Case("size-3840x2160", 3840, 2160, time_limit_s=600.0))
    for kind in ("zeros", "hdr", "special"):
        cases.append(Case(f"colour-{kind}-features3", *s, colour=kind, defines={"SSILVB_FEATURES": "3"}))
    return cases


def run_stress(cases: list[Case], out: Path, device: str = "auto", progress=print) -> list[tuple]:
    """Every case: (case, problems, seconds). Failures are shrunk and written under `out`. CHECKS["n"] then
    holds the invariant checks of this sweep (shrinking included)."""
    CHECKS["n"] = 0
    results = []
    with Device(device) as dev:
        for i, case in enumerate(cases, 1):
            t0 = time.perf_counter()
            problems = check(case, dev)
            dt = time.perf_counter() - t0
            where = ""
            if problems:
                small = shrink(case, dev)
                where = f" -> {write_failure(small, check(small, dev) or problems, out)}"
            results.append((case, problems, dt))
            progress(f"[{i}/{len(cases)}] {case.name:36} {case.width}x{case.height:<5} "
                     f"{'FAIL' if problems else 'ok':4} {dt:6.2f} s"
                     + (f"  {'; '.join(problems)}{where}" if problems else ""))
    return results


def shrink(case: Case, dev: Device, effect=DEFAULT_EFFECT) -> Case:
    """The smallest frame (halving each side, down to 1 x 1) on which the case still fails."""
    best = case
    w, h = case.width, case.height
    while w > 1 or h > 1:
        w, h = max(1, w // 2), max(1, h // 2)
        smaller = case.resized(w, h)
        if check(smaller, dev, effect):
            best = smaller
        else:
            break
    return best


def write_failure(case: Case, problems: list[str], folder: Path) -> Path:
    cap = make_capture(case)
    out = folder / case.name.replace("@", "-")
    # The capture format holds finite values only (half-float colour): the exact depth field, NaN and
    # infinities included, goes to raw_depth.npy beside it.
    colour = np.clip(np.nan_to_num(cap.colour, nan=0.0, posinf=65504.0, neginf=-65504.0), -65504, 65504)
    depth = np.nan_to_num(cap.depth, nan=0.5, posinf=1.0, neginf=0.0)
    write_capture(out, colour, depth, cap.camera, cap.reshade_depth, overwrite=True)
    (out / "case.json").write_text(json.dumps({**case.__dict__, "problems": problems}, indent=2) + "\n")
    np.save(out / "raw_depth.npy", cap.depth, allow_pickle=False)  # the exact field, NaN included
    return out
