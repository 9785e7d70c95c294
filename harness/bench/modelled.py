"""Modelled GPU time for bench records: each configuration compiled by AMD's compiler (harness.isa) and its
counts run through the throughput model (harness.isa.model) at 1920 x 1080, with the slice pass's loop trips
taken from the configuration (slices, steps and far steps per side, from SSILVB.fx's own quality table) and
from what the capture let the effect skip (the bench's sky, full-mask and off-screen fractions, measured at
the capture's size). The figure is this capture's content at 1080p on the named board."""
from __future__ import annotations

import re
from pathlib import Path

from .. import isa
from ..errors import HarnessError
from ..isa import model
from ..run import collect_definitions
from .configs import Config, _effect

MODEL_SIZE = (1920, 1080)
SLICE_PASS = "Slices"


def quality_table(cfg: Config) -> list[tuple[int, int, int]]:
    """SSILVB_QUALITY of the configuration's effect: (slices, steps, far steps) per quality preset."""
    text = _effect(cfg.effect).pre.text  # preprocessed: the baselines include SSILVB.fx
    m = re.search(r"SSILVB_QUALITY\s*\[\s*\d+\s*\]\s*=\s*\{([^}]*)\}", text)
    if m is None:
        raise HarnessError("SSILVB.fx declares no SSILVB_QUALITY table: the model cannot count the slice loop")
    return [tuple(int(x) for x in t) for t in re.findall(r"int3\(\s*(\d+)\s*,\s*(\d+)\s*,\s*(\d+)\s*\)", m.group(1))]


def _value(cfg: Config, name: str) -> float:
    u = cfg.uniforms.get(name)
    if u is not None:
        return float(u)
    return float(_effect(cfg.effect).uniforms[name].default[0])


def slice_trips(cfg: Config, capture, skipped: dict) -> tuple[dict[int, float], float]:
    """The slice pass's loop trips by depth ({1: slices, 2: sides, 3: steps taken per side}) and the share of
    its pixels that march (not skipped as sky or for a tiny radius). Without a capture (None) and with no
    skipped fractions: every pixel marches every step at the effect's default radius."""
    table = quality_table(cfg)
    q = int(_value(cfg, "SSILVB_Quality"))
    if q < len(table):
        slices, steps, far = table[q]
    else:
        slices, steps, far = (int(_value(cfg, n)) for n in
                              ("SSILVB_CustomSlices", "SSILVB_CustomSteps", "SSILVB_CustomFarSteps"))
    features = int(cfg.defines.get("SSILVB_FEATURES", "2"))
    values = capture.values() if capture is not None else {}
    radius = float(values.get("ao_radius", _value(cfg, "SSILVB_Radius")))
    if features < 2 or "GTAO" in cfg.effect.name or _value(cfg, "SSILVB_IndirectRadius") <= radius:
        far = 0
    marching = max(1.0 - skipped.get("sky_pixels", 0.0) - skipped.get("tiny_radius_pixels", 0.0), 1e-6)
    lost = (skipped.get("fullmask_samples", 0.0) + skipped.get("offscreen_samples", 0.0)) / marching
    return {1: float(slices), 2: 2.0, 3: (steps + far) * max(1.0 - lost, 0.0)}, marching


def config_jobs(configs: list[Config], width: int, height: int) -> list[dict]:
    """harness.isa jobs for bench configurations: each one's effect with its definitions (a preset's too)."""
    from ..preset import read_preset
    jobs = []
    for c in configs:
        p = read_preset(c.preset) if c.preset else None
        defs = collect_definitions(width, height, None, p.definitions(Path(c.effect).name) if p else {}, c.defines)
        jobs.append(isa.job(c.name, c.effect, defs, width, height))
    return jobs


def measure_configs(configs: list[Config], families: set[str]) -> dict[str, dict]:
    """{family: {config name: [pass figures]}} for the configurations, compiled at the model's size."""
    for c in configs:
        if c.preset is not None:  # its slices and steps are the preset's uniforms, which the model does not read
            raise HarnessError(f"configuration {c.name}: the GPU model takes built-in configurations, not presets")
    jobs = config_jobs(configs, *MODEL_SIZE)
    return {f: isa.measure(jobs, f)["configs"] for f in sorted(families)}


def modelled_ms(passes: list[dict], cfg: Config, capture, skipped: dict, b: model.Board) -> dict:
    """The technique's modelled milliseconds on board `b`: {"ms", "slices_ms", "bound"} (the slice pass's
    bound: arithmetic or texture)."""
    trips, marching = slice_trips(cfg, capture, skipped)
    total, slices = 0.0, None
    for p in passes:
        pixels = p["width"] * p["height"]
        if p["name"] == SLICE_PASS:
            slices = model.pass_ms(p, b, pixels * marching, trips)
            total += slices["ms"]
        else:
            total += model.pass_ms(p, b, pixels)["ms"]
    return {"ms": total, "slices_ms": slices["ms"] if slices else None, "bound": slices["bound"] if slices else None}


def add_modelled(records: list[dict], configs: list[Config], captures: list, boards: list[str]) -> None:
    """Adds record["modelled"][board] to every record (which must carry its skipped fractions)."""
    bs = [model.board(n) for n in boards]
    foreign = [c.name for c in configs if c.outputs]
    if foreign:  # the model counts SSILVB's slice loop: an effect it does not know has no model
        raise HarnessError(f"--model covers SSILVB and its baselines, not {', '.join(foreign)}: run those "
                           "without --model (ssilvb isa --effect FILE.fx gives their compiler statistics)")
    figures = measure_configs(configs, {b.family for b in bs})
    by_name = {c.name: c for c in configs}
    caps = {c.name: c for c in captures}
    for r in records:
        cfg = by_name[r["config"]]
        r["modelled"] = {n: modelled_ms(figures[b.family][cfg.name], cfg, caps[r["capture"]], r["skipped"], b)
                         for n, b in zip(boards, bs, strict=True)}
