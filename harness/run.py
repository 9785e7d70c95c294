"""The harness's Python API: compile an effect, run it over a capture, write what it produced.

    from harness import load_capture, compile_effect, run_effect
    cap = load_capture("captures/demo-room")
    result = run_effect(cap, preset="presets/quality/high-half.ini", uniforms={"SSILVB_DebugView": "2"})
    result.outputs["SSILVB_NormalsTex"]   # (H, W, 4) float32
    result.pass_ms                        # {"ViewDepth": ..., "Normals": ..., "Output": ...} medians

Settings come from, lowest precedence first: the .fx defaults; the preset; the capture's metadata (its
ReShade depth settings as definitions, its camera for uniforms annotated `capture = "key"`); explicit
definitions and uniform values.
"""
from __future__ import annotations

import dataclasses
import json
import os
import shutil
import statistics
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import fx
from .capture import Capture
from .errors import HarnessError, PresetError
from .gpu import Device, EffectRunner
from .io import write_image, write_text
from .preset import global_definitions, read_preset
from .sources import FRAME_MS, Clock

REPO = Path(__file__).resolve().parent.parent
DEFAULT_EFFECT = REPO / "shaders" / "SSILVB.fx"
# Like ReShade's effect search path: includes resolve against the effect's folder, then these.
INCLUDE_DIRS = [REPO / "shaders"]
# ReShade.fxh and ReShadeUI.fxh written for this project (shaders/reshade/): searched last for every effect,
# after its own folder and the include folders, as a ReShade installation provides its own.
RESHADE_HEADERS = REPO / "shaders" / "reshade"


@dataclass
class Compiled:
    effect: fx.Effect
    modules: dict
    definitions: dict
    compile_ms: float

    @property
    def cached(self) -> bool:
        return all(m.cached for m in self.modules.values())


@dataclass
class RunResult:
    capture: str
    device: dict
    definitions: dict
    uniforms: dict
    timings: list                   # per timed run: {pass name: GPU ms}
    outputs: dict = field(repr=False)  # texture name -> (H, W, C) float32; "final" is the presented frame
    harness_ms: dict = field(default_factory=dict)  # compile, setup, upload, readback (wall clock)
    validation: list = field(default_factory=list)
    input: np.ndarray | None = field(default=None, repr=False)  # the capture's colour, as presented
    declared: dict = field(default_factory=dict)  # the effect's results: name -> (texture, channels[, invert])
    views: dict = field(default_factory=dict)     # the effect's debug views: name -> (uniform, value)
    sources: dict = field(default_factory=dict)   # {"definitions": {name: where}, "uniforms": {name: where}}
    warnings: list = field(default_factory=list)  # where a preset and the capture disagree

    def result(self, name: str) -> np.ndarray | None:
        """A result the effect declares (`output = "name:channels"` on a texture), e.g. "ao" or "indirect":
        (H, W) for one channel, (H, W, C) for several; None where the effect declares none."""
        if name not in self.declared or self.declared[name][0] not in self.outputs:
            return None
        tex, channels, *invert = self.declared[name]
        data = self.outputs[tex][..., channels]
        if invert and invert[0]:  # a mapping that names an occlusion (1 - visibility) channel
            data = 1.0 - data
        if self.input is not None and data.shape[:2] != self.input.shape[:2]:
            # a result at another size (an effect's half-resolution buffer), resampled to the frame's
            import cv2
            h, w = self.input.shape[:2]
            data = cv2.resize(np.ascontiguousarray(data, np.float32), (w, h), interpolation=cv2.INTER_LINEAR)
        return data[..., 0] if data.ndim == 3 and len(channels) == 1 else data

    @property
    def pass_ms(self) -> dict[str, float]:
        return {p: statistics.median(t[p] for t in self.timings) for p in self.timings[0]}

    @property
    def total_ms(self) -> list[float]:
        return [sum(t.values()) for t in self.timings]


def collect_definitions(width: int, height: int, capture: Capture | None, preset_defs: dict,
                        defines: dict, modern_host: bool = True, sources: dict | None = None,
                        preset_name: str = "the preset", global_defs: dict | None = None,
                        global_name: str = "ReShade.ini") -> dict[str, str]:
    """ReShade's macros < capture depth settings (global, as in ReShade.ini) < a ReShade.ini's own global
    definitions (`global_defs`: the user's settings, tried on the frame) < preset (root, then its effect
    section) < explicit -D: the order ReShade applies them in (it looks a name up in the preset's effect
    section, its root, then ReShade.ini). `sources`, when given, receives where each definition came from."""
    src = {} if sources is None else sources
    defs = fx.reshade_macros(width, height, 8 if modern_host else None)
    src.update(dict.fromkeys(defs, "ReShade"))
    if capture is not None:
        if capture.colour_encoding == "linear":  # an HDR back buffer: scRGB, 16-bit float (ReShade 5+)
            defs["BUFFER_COLOR_SPACE"] = "2"
            if modern_host:
                defs["BUFFER_COLOR_BIT_DEPTH"] = "16"
        cap = capture.definitions()
        defs.update(cap)
        src.update(dict.fromkeys(cap, "capture (global depth settings)"))
    if global_defs:
        defs.update(global_defs)
        src.update(dict.fromkeys(global_defs, global_name))
    defs.update(preset_defs)
    src.update(dict.fromkeys(preset_defs, preset_name))
    defs.update({k: str(v) for k, v in defines.items()})
    src.update(dict.fromkeys(defines, "-D"))
    return defs


_DEPTH_WARNING = ("{preset} sets {name}={value} over the capture's {own}: it wins, as in ReShade (where a preset's "
                  "definitions override ReShade.ini's, and ReShade.ini's are what the capture stands for), and the "
                  "depth may be read wrongly")
_CAMERA_WARNING = ("{where} sets {name}={value}, the capture's {key} says {own}: the capture's wins (it measured the "
                   "frame); pass --set {name}=... to override it")


def precedence_warnings(capture: Capture | None, preset_defs: dict, preset_values: dict, effect: fx.Effect,
                        preset_name: str = "the preset") -> list[str]:
    """Where a preset contradicts the capture: depth settings it overrides, camera values it cannot."""
    if capture is None:
        return []
    out = []
    own = capture.definitions()
    for name, value in preset_defs.items():
        if name in own and str(value) != own[name]:
            out.append(_DEPTH_WARNING.format(preset=preset_name, name=name, value=value, own=own[name]))
    meta = capture.values()
    for name, (text, where) in preset_values.items():
        u = effect.uniforms.get(name)
        key = u.annotations.get("capture") if u is not None else None
        if isinstance(key, str) and key in meta:
            try:
                same = all(abs(float(x) - float(meta[key])) <= 1e-6 * max(1.0, abs(float(meta[key])))
                           for x in str(text).split(","))
            except ValueError:
                same = False
            if not same:
                out.append(_CAMERA_WARNING.format(where=where, name=name, value=text, key=key, own=meta[key]))
    return out


def default_include_dirs(effect_path: str | Path) -> list[Path]:
    """The include search path of an effect when none is given: shaders/ for this repository's own effects
    (the baselines include SSILVB.fx from there), none for an effect anywhere else."""
    path = Path(effect_path).resolve()
    return list(INCLUDE_DIRS) if any(path.is_relative_to(d.resolve()) for d in INCLUDE_DIRS) else []


_COMPILED: dict = {}  # (effect, definitions, technique, include dirs, sources' fingerprint) -> Compiled
_COMPILED_MAX = 64


def compile_effect(effect_path: str | Path = DEFAULT_EFFECT, width: int = 1920, height: int = 1080,
                   definitions: dict | None = None, technique: str | None = None,
                   include_dirs: list | None = None) -> Compiled:
    """Preprocess, parse and compile every entry point of a technique (SPIR-V cached on disk). Includes resolve
    against the including file's folder, the effect's, then `include_dirs` (ReShade's EffectSearchPaths; by
    default this repository's shaders/ for an effect inside it, and nothing else for any other: a copy of an
    effect without its headers does not compile against the repository's). Within one process
    the whole result is reused while the definitions and every source file (by size and modification time)
    are unchanged: the bench and stress run one effect over many captures, and preprocessing alone took
    about 50 ms per run."""
    t0 = time.perf_counter()
    defs = definitions if definitions is not None else fx.reshade_macros(width, height)
    dirs = default_include_dirs(effect_path) if include_dirs is None else include_dirs
    dirs = [*dirs, RESHADE_HEADERS] if RESHADE_HEADERS not in dirs else list(dirs)
    path = Path(effect_path).resolve()
    key = (str(path), tuple(sorted(defs.items())), technique, tuple(str(d) for d in dirs),
           fx.source_fingerprint(dict.fromkeys(Path(d).resolve() for d in (path.parent, *dirs)))
           if path.is_file() else None)
    hit = _COMPILED.get(key)
    if hit is not None:
        modules = {k: dataclasses.replace(m, cached=True) for k, m in hit.modules.items()}
        return Compiled(hit.effect, modules, defs, (time.perf_counter() - t0) * 1e3)
    effect = fx.load_effect(effect_path, defs, dirs)
    modules = fx.compile_technique(effect, technique)
    result = Compiled(effect, modules, defs, (time.perf_counter() - t0) * 1e3)
    if len(_COMPILED) >= _COMPILED_MAX:
        _COMPILED.pop(next(iter(_COMPILED)))
    _COMPILED[key] = result
    return result


def parse_uniform_value(u: fx.Uniform, text: str, where: str) -> list:
    """A preset or --set value for uniform `u`, checked against its type and annotated range."""
    parts = [p.strip() for p in str(text).split(",")]
    if len(parts) == 1 and u.size > 1:
        parts = parts * u.size
    if len(parts) != u.size:
        raise PresetError(f"{where}: {u.name} is a {u.type_name}, which takes {u.size} values; got {len(parts)}")
    out = []
    for p in parts:
        try:
            if "_" in p:  # Python reads 1_0 as 10; ReShade does not
                raise ValueError
            if u.base == "bool":
                if p.lower() not in ("0", "1", "true", "false"):
                    raise ValueError
                out.append(p.lower() in ("1", "true"))
            elif u.base in ("int", "uint"):
                out.append(int(float(p)) if float(p).is_integer() else int("x"))
            else:
                v = float(p)
                if v != v or v in (float("inf"), float("-inf")):
                    raise ValueError
                out.append(v)
        except ValueError:
            raise PresetError(f"{where}: {u.name} ({u.type_name}) cannot be {text!r}") from None
    lo, hi = u.annotations.get("ui_min"), u.annotations.get("ui_max")
    if u.base != "bool" and isinstance(lo, (int, float)) and isinstance(hi, (int, float)):
        for v in out:
            if not lo <= v <= hi:
                raise PresetError(f"{where}: {u.name} = {v:g} is outside its range [{lo:g}, {hi:g}]")
    if u.annotations.get("ui_type") in ("combo", "radio") and isinstance(u.annotations.get("ui_items"), str):
        n_items = len([s for s in u.annotations["ui_items"].split("\0") if s])
        for v in out:
            if not 0 <= v < n_items:
                raise PresetError(f"{where}: {u.name} = {v} is not an item index (0 to {n_items - 1})")
    return out


def resolve_uniforms(effect: fx.Effect, capture: Capture | None, preset_values: dict,
                     values: dict, sources: dict | None = None) -> dict[str, list]:
    """Uniform values: .fx defaults < preset < capture metadata (`capture = "key"`: what the capture measured,
    its camera and the radius its references were made with) < explicit values. `sources`, when given,
    receives where each value came from."""
    src = {} if sources is None else sources
    out = {name: list(u.default) for name, u in effect.uniforms.items()}
    src.update(dict.fromkeys(out, "the effect's default"))

    def apply(name, text, where):
        u = effect.uniforms.get(name)
        if u is None:
            raise PresetError(f"{where}: the effect declares no uniform {name!r} "
                              f"(it has: {', '.join(effect.uniforms)})")
        if u.source:
            raise PresetError(f"{where}: {name} is fed by the runtime (source = {u.source!r})")
        out[name] = parse_uniform_value(u, text, where)
        src[name] = where

    for name, (text, where) in preset_values.items():
        apply(name, text, where)
    if capture is not None:
        meta = capture.values()
        for name, u in effect.uniforms.items():
            key = u.annotations.get("capture")
            if isinstance(key, str) and key in meta:
                out[name] = [meta[key]] * u.size
                src[name] = f"capture ({key})"
    for name, text in values.items():
        apply(name, text, "--set")
    return out


def run_effect(capture: Capture, effect_path: str | Path = DEFAULT_EFFECT, preset: str | Path | None = None,
               defines: dict | None = None, uniforms: dict | None = None, device: str | Device = "auto",
               repeat: int = 3, warmup: int = 1, read: bool = True, validation: bool = False,
               modern_host: bool = True, technique: str | None = None,
               include_dirs: list | None = None, reshade_ini: str | Path | None = None,
               frames: int | None = None, frame_ms: float = FRAME_MS) -> RunResult:
    """Run the effect's technique over one capture. `device` is a kind ("auto", "cpu", "gpu") or an open
    Device (reused across calls: its validation messages accumulate in Device.messages). `include_dirs`: the
    include search path after the effect's own folder (compile_effect). `reshade_ini`: a ReShade.ini whose
    [GENERAL] PreprocessorDefinitions apply as the global ones (over the capture's). Every run is a new frame
    of the game: `source = "..."` uniforms advance (harness.sources), render targets keep what the last frame
    left. `frames`: run exactly that many frames, all timed (for effects that accumulate), instead of
    `warmup` + `repeat`."""
    p = read_preset(preset) if preset else None
    global_defs = global_definitions(read_preset(reshade_ini)) if reshade_ini else {}
    effect_name = Path(effect_path).name
    def_sources, uniform_sources = {}, {}
    preset_defs, preset_values = (p.definitions(effect_name), p.uniforms(effect_name)) if p else ({}, {})
    defs = collect_definitions(capture.width, capture.height, capture, preset_defs, defines or {}, modern_host,
                               def_sources, str(preset), global_defs, str(reshade_ini))
    compiled = compile_effect(effect_path, capture.width, capture.height, defs, technique, include_dirs)
    values = resolve_uniforms(compiled.effect, capture, preset_values, uniforms or {}, uniform_sources)
    clock = Clock(compiled.effect, capture.width, capture.height, frame_ms)
    fed: dict = {}  # the source values of the latest frame

    def next_frame(n: int) -> None:
        fed.update(clock.values(n))
        runner.set_uniforms(fed)

    uniform_sources.update({n: f"runtime ({u.source})" for n, u in compiled.effect.uniforms.items() if u.source})
    if frames is not None:
        if frames < 1:
            raise HarnessError(f"frames must be at least 1, not {frames}")
        repeat, warmup = frames, 0
    warnings = precedence_warnings(capture, {k: v for k, v in global_defs.items()
                                             if k not in (defines or {}) and k not in preset_defs},
                                   {}, compiled.effect, str(reshade_ini))
    warnings += precedence_warnings(capture, {k: v for k, v in preset_defs.items() if k not in (defines or {})},
                                    {k: v for k, v in preset_values.items() if k not in (uniforms or {})},
                                    compiled.effect, str(preset))
    own = not isinstance(device, Device)
    dev = Device(device, validation=validation) if own else device
    n_messages = len(dev.messages)
    harness_ms = {"compile": compiled.compile_ms}
    try:
        t0 = time.perf_counter()
        runner = EffectRunner(dev, compiled.effect, compiled.modules, capture.width, capture.height, technique)
        with runner:
            runner.set_uniforms(values)
            harness_ms["setup"] = (time.perf_counter() - t0) * 1e3
            t0 = time.perf_counter()
            runner.upload(capture.colour, capture.depth)
            harness_ms["upload"] = (time.perf_counter() - t0) * 1e3
            t0 = time.perf_counter()
            timings = runner.execute(repeat=repeat, warmup=warmup,
                                     before=next_frame)
            values.update(fed)  # what the last frame, the one read, was fed (a second draw would advance random)
            harness_ms["execute_wall"] = (time.perf_counter() - t0) * 1e3
            outputs = {}
            t0 = time.perf_counter()
            if read:
                outputs = runner.read_many(runner.render_targets() + ["<final>"])
                outputs["final"] = outputs.pop("<final>")
            harness_ms["readback"] = (time.perf_counter() - t0) * 1e3
        result = RunResult(capture.name, dev.describe(), defs, values, timings, outputs, harness_ms,
                           list(dev.messages[n_messages:]), capture.colour, compiled.effect.outputs(),
                           compiled.effect.views(), {"definitions": def_sources, "uniforms": uniform_sources},
                           warnings)
    finally:
        if own:
            dev.close()
    return result


def run_effects(capture: Capture, effects: list[tuple], device: str | Device = "auto") -> list[dict]:
    """Several effects in one technique list, as ReShade runs them: each (effect path, definitions, uniforms)
    renders over the frame the one before it presented, and textures of the same name are one texture. Every
    effect's render targets are read after the last has run (what each would then read), with its final frame.
    """
    own = not isinstance(device, Device)
    dev = Device(device) if own else device
    runners, finals, shared = [], [], {}
    try:
        colour = capture.colour
        for path, defines, uniforms in effects:
            defs = collect_definitions(capture.width, capture.height, capture, {}, defines or {})
            compiled = compile_effect(path, capture.width, capture.height, defs)
            runner = EffectRunner(dev, compiled.effect, compiled.modules, capture.width, capture.height,
                                  shared=shared)
            runners.append(runner)
            shared.update({n: img for n, img in runner.images.items() if not compiled.effect.textures[n].semantic})
            runner.set_uniforms(resolve_uniforms(compiled.effect, capture, {}, uniforms or {}))
            runner.upload(colour, capture.depth)
            runner.execute(repeat=1, warmup=0)
            finals.append(runner.read_many(["<final>"])["<final>"])
            colour = finals[-1][..., :3]
        return [{**r.read_many(r.render_targets()), "final": f} for r, f in zip(runners, finals, strict=True)]
    finally:
        for r in reversed(runners):
            r.close()
        if own:
            dev.close()


def commit() -> str:
    """This checkout's commit (`git rev-parse --short HEAD`), with `-dirty` when tracked files have changes."""
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (rev + ("-dirty" if dirty else "")) or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


# -------------------------------------------------------------------------------------------------------------
# Writing results

def write_outputs(result: RunResult, folder: Path, effect_path: str | Path) -> list[Path]:
    """`final.exr`, `final.png`, one EXR per render target (named after the texture), `input.png` (the
    capture's colour, to put next to the output), and `run.json`. Written into a temporary folder beside
    `folder`, which then replaces it whole: an interrupted run leaves the previous outputs as they were, and
    no output of an earlier run (other definitions, other targets) survives beside the new ones."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise HarnessError(f"{folder} exists and is not a folder: it cannot take the outputs")
    folder.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{folder.name}.", suffix=".partial", dir=folder.parent))
    try:
        names = _write_output_files(result, tmp, effect_path)
        old = None
        if folder.exists():
            old = folder.with_name(f".{folder.name}.{os.getpid()}.old")
            folder.rename(old)
        tmp.rename(folder)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [folder / n for n in names]


def _write_output_files(result: RunResult, folder: Path, effect_path: str | Path) -> list[str]:
    written = []
    if result.input is not None:
        p = folder / "input.png"
        write_image(p, result.input)
        written.append(p)
    for name, data in result.outputs.items():
        p = folder / f"{name}.exr"
        write_image(p, data)
        written.append(p)
    if "final" in result.outputs:
        p = folder / "final.png"
        write_image(p, result.outputs["final"])
        written.append(p)
    pass_ms = result.pass_ms
    totals = result.total_ms
    info = {
        "capture": result.capture, "effect": str(effect_path), "device": result.device,
        "passes": [{"name": k, "gpu_ms_median": v,
                    "gpu_ms_min": min(t[k] for t in result.timings),
                    "gpu_ms_max": max(t[k] for t in result.timings)} for k, v in pass_ms.items()],
        "total_gpu_ms_median": statistics.median(totals), "timed_runs": len(result.timings),
        "harness_ms": result.harness_ms, "definitions": result.definitions, "uniforms": result.uniforms,
        "sources": result.sources, "warnings": result.warnings,
    }
    p = folder / "run.json"
    write_text(p, json.dumps(info, indent=2) + "\n")
    written.append(p)
    return [w.name for w in written]
