"""`ssilvb tune`: the configuration with the lowest error (of the final frame, by default) whose time fits a
budget on the given captures (on the current device), written as a ReShadePreset.ini with the captures' camera
settings (their depth settings belong in ReShade.ini: `depth_settings`)."""
from __future__ import annotations

import statistics
from pathlib import Path

from .. import fx
from ..capture import Capture
from ..errors import HarnessError
from ..preset import join_definitions, new_preset, read_preset, update_definitions
from ..run import INCLUDE_DIRS
from . import run_bench
from .configs import Config, builtin

CANDIDATES = ["low", "medium", "high", "ultra", "low-half", "medium-half", "high-half", "ultra-half"]
# What tune minimises: the record's error key and how it is named.
OBJECTIVES = {"final": ("final_flip", "final FLIP"), "ao": ("ao_mae", "AO MAE")}


def tune(captures: list[Capture], budget_ms: float, out: Path, candidates: list[str] | None = None,
         repeat: int = 3, device: str = "auto", progress=print, settings_only: bool = False,
         objective: str = "final", budget_model: str | None = None) -> tuple[Config, list[dict]]:
    """The configuration with the lowest mean error within `budget_ms`: the final frame's HDR-FLIP against the
    reference frame (`objective` "final", what a player sees) or the AO buffer's error ("ao"); the costliest
    within the budget where the captures have no such reference. `settings_only`: write only the configuration
    (a quality preset for any game), not the captures' depth and camera settings. `budget_model`: a board of
    harness.isa.model; the budget is then in its modelled milliseconds at 1080p, not this device's."""
    if objective not in OBJECTIVES:
        raise HarnessError(f"unknown objective {objective!r} ({', '.join(OBJECTIVES)})")
    key, label = OBJECTIVES[objective]
    depth = {tuple(sorted(c.reshade_depth.items())) for c in captures}
    if len(depth) != 1 and not settings_only:
        raise HarnessError("the captures disagree on their ReShade depth settings: tune one game at a time")
    table = builtin()
    unknown = [n for n in (candidates or CANDIDATES) if n not in table]
    if unknown:
        raise HarnessError(f"unknown configuration {unknown[0]!r} (`ssilvb bench --list` lists them)")
    configs = [table[n] for n in (candidates or CANDIDATES)]
    if budget_model:
        from ..isa import model
        model.board(budget_model)
    # The model needs what each capture let the effect skip (the bench's skip counters)
    records = run_bench(captures, configs, repeat, device, progress, skips=budget_model is not None)
    if budget_model:
        from .modelled import add_modelled
        add_modelled(records, configs, captures, [budget_model])

    def cost(r):
        return r["modelled"][budget_model]["ms"] if budget_model else r["total_ms"]
    where = f"modelled on {budget_model} at 1080p" if budget_model else f"on {records[0]['device']}"
    summary = []
    for cfg in configs:
        rows = [r for r in records if r["config"] == cfg.name]
        errs = [r["error"][key] for r in rows if r["error"][key] is not None]
        summary.append({"config": cfg, "ms": statistics.mean(cost(r) for r in rows),
                        "error": statistics.mean(errs) if len(errs) == len(rows) else None})
    fitting = [s for s in summary if s["ms"] <= budget_ms]
    for s in summary:
        fits = "fits" if s["ms"] <= budget_ms else "over budget"
        err = "no reference" if s["error"] is None else f"{label} {s['error']:.4f}"
        progress(f"  {s['config'].name:12} {s['ms']:8.2f} ms  {err:22} {fits}")
    if not fitting:
        fastest = min(summary, key=lambda s: s["ms"])
        raise HarnessError(f"no configuration fits {budget_ms:g} ms {where}; the fastest, "
                           f"{fastest['config'].name}, takes {fastest['ms']:.2f} ms")
    scored = [s for s in fitting if s["error"] is not None]
    best = min(scored, key=lambda s: s["error"]) if scored else max(fitting, key=lambda s: s["ms"])
    why = (f"lowest {label} ({best['error']:.4f}) of the {len(fitting)} configurations within {budget_ms:g} ms"
           if scored else f"the costliest within {budget_ms:g} ms (the captures have no reference for {label})")
    progress(f"tune: chose {best['config'].name} ({best['ms']:.2f} ms {where}): {why}")
    write_preset(best["config"], None if settings_only else captures[0], out)
    return best["config"], summary


def write_preset(cfg: Config, capture: Capture | None, out: Path) -> Path:
    """A ReShadePreset.ini for SSILVB.fx: the capture's camera (when given: the uniforms bound to its keys),
    the configuration's definitions and uniform values. Onto an existing preset (a user's, with other effects)
    these merge: other effects' techniques, sections and definitions stay as they were. The capture's depth
    settings are not written (a preset's would override ReShade.ini's for every effect): `depth_settings`
    says what ReShade.ini needs."""
    eff = fx.load_effect(cfg.effect, fx.reshade_macros(64, 64), INCLUDE_DIRS)
    # No comment lines: ReShade rewrites presets without them (tune prints why it chose the configuration).
    p = read_preset(out) if Path(out).is_file() else new_preset(out)
    name = Path(cfg.effect).name
    if cfg.defines:
        update_definitions(p, None, cfg.defines)
    entry = f"{cfg.technique}@{name}"
    for key in ("TechniqueSorting", "Techniques"):
        have = [t for t in p.root.get(key, ("", 0))[0].split(",") if t]
        p.set(None, key, ",".join(have if entry in have else [*have, entry]))
    values = capture.values() if capture else {}
    for uname, u in eff.uniforms.items():
        key = u.annotations.get("capture")
        if isinstance(key, str) and key in values and key != "ao_radius":
            p.set(name, uname, int(values[key]) if u.base in ("int", "uint") else float(values[key]))
    for uname, text in cfg.uniforms.items():
        p.set(name, uname, int(text) if eff.uniforms[uname].base in ("int", "uint") else float(text))
    return p.write()


def depth_settings(capture: Capture) -> str:
    """The line ReShade.ini's [GENERAL] section needs for this capture's game."""
    return "PreprocessorDefinitions=" + join_definitions(capture.definitions())
