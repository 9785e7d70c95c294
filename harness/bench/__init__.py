"""`ssilvb bench`: run time against error, for each configuration over each capture with references.

A record per (capture, configuration), with exactly the keys of RECORD_KEYS (documented in README.md):
per-pass GPU milliseconds (medians of `repeat` timed runs after one warm-up), total time with its min and
max, errors against the capture's references (null where it has none), and what each skip skipped,
measured in a second, untimed run compiled with SSILVB_DEBUG 1.
"""
from __future__ import annotations

import statistics
import subprocess

import numpy as np

from ..capture import Capture
from ..gpu import Device
from ..io import to_linear, to_srgb
from ..metrics import ao_errors, flip, relative_errors, ssim
from ..run import REPO, run_effect
from .configs import Config, resolve

RECORD_KEYS = ("capture", "config", "technique", "device", "commit", "width", "height", "passes", "total_ms",
               "total_ms_min", "total_ms_max", "error", "skipped")
ERROR_KEYS = ("ao_mae", "ao_rmse", "gi_rel_rmse", "gi_bias", "final_flip", "final_ssim")
# Where SSILVB.fx (and its baselines) leave their results.
AO_OUTPUT = ("SSILVB_DenoisedTex", 3)


def commit() -> str:
    try:
        rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True,
                             text=True, timeout=10).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=REPO,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return (rev + ("-dirty" if dirty else "")) or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _errors(cap: Capture, cfg: Config, outputs: dict) -> dict:
    err = dict.fromkeys(ERROR_KEYS)
    if cfg.defines.get("SSILVB_FETCH_ONLY") == "1":
        return err  # the roofline twin makes no image
    if "ao" in cap.references and AO_OUTPUT[0] in outputs:
        err.update(ao_errors(outputs[AO_OUTPUT[0]][..., AO_OUTPUT[1]], cap.references["ao"]))
    # Indirect light exists from SSILVB_FEATURES 2 on (the GTAO baseline computes none).
    if "indirect" in cap.references and int(cfg.defines.get("SSILVB_FEATURES", "2")) >= 2 and \
            cfg.technique != "SSILVB_GTAO":
        err.update(relative_errors(outputs[AO_OUTPUT[0]][..., :3], cap.references["indirect"]))
    if "final" in cap.references and "final" in outputs:
        ref = cap.references["final"]
        out = outputs["final"][..., :3]
        out_lin = to_linear(out) if cap.colour_encoding == "srgb" else out
        err["final_flip"] = flip(ref, out_lin)
        err["final_ssim"] = ssim(to_srgb(ref), out if cap.colour_encoding == "srgb" else to_srgb(out))
    return err


def _skipped(cap: Capture, cfg: Config, dev: Device) -> dict:
    """Fractions skipped by each skip path, from the SSILVB_DEBUG targets of the same configuration."""
    if cfg.defines.get("SSILVB_FETCH_ONLY") == "1":
        return {}
    res = run_effect(cap, cfg.effect, cfg.preset, {**cfg.defines, "SSILVB_DEBUG": "1"}, cfg.uniforms, dev,
                     repeat=1, warmup=0)
    skips, classes = res.outputs["SSILVB_SlicesSkipsTex"], res.outputs["SSILVB_SlicesDebugTex"]
    return {"sky_pixels": float(skips[..., 0].mean()), "tiny_radius_pixels": float(skips[..., 1].mean()),
            "fullmask_samples": float(skips[..., 2].mean()), "offscreen_samples": float(skips[..., 3].mean()),
            "nonew_samples": float(classes[..., 0].mean())}


def _near(cap: Capture, cfg: Config, outputs: dict) -> dict:
    """Indirect light against the within-radius reference: the method's own error, without the radius's.
    Not part of the JSON records (their keys are fixed); the Markdown tables show it."""
    if "indirect_near" not in cap.references or int(cfg.defines.get("SSILVB_FEATURES", "2")) < 2 or \
            cfg.technique == "SSILVB_GTAO" or cfg.defines.get("SSILVB_FETCH_ONLY") == "1":
        return {}
    e = relative_errors(outputs[AO_OUTPUT[0]][..., :3], cap.references["indirect_near"])
    return {"near_rel_rmse": e["gi_rel_rmse"], "near_bias": e["gi_bias"]}


def run_bench(captures: list[Capture], configs: list[Config], repeat: int = 5, device: str = "auto",
              progress=print, skips: bool = True, extras: dict | None = None) -> list[dict]:
    """One record per (capture, configuration). `extras`, when given, receives figures outside the record
    schema, by (capture, configuration): the indirect-light error against the within-radius reference."""
    records = []
    rev = commit()
    with Device(device) as dev:
        total = len(captures) * len(configs)
        for ci, cap in enumerate(captures):
            for ki, cfg in enumerate(configs):
                res = run_effect(cap, cfg.effect, cfg.preset, cfg.defines, cfg.uniforms, dev, repeat=repeat,
                                 warmup=1)
                totals = res.total_ms
                rec = {
                    "capture": cap.name, "config": cfg.name, "technique": cfg.technique,
                    "device": res.device["name"], "commit": rev, "width": cap.width, "height": cap.height,
                    "passes": res.pass_ms, "total_ms": statistics.median(totals), "total_ms_min": min(totals),
                    "total_ms_max": max(totals), "error": _errors(cap, cfg, res.outputs),
                    "skipped": _skipped(cap, cfg, dev) if skips else {},
                }
                records.append(rec)
                if extras is not None:
                    extras[(cap.name, cfg.name)] = _near(cap, cfg, res.outputs)
                e = rec["error"]["ao_mae"]
                progress(f"[{ci * len(configs) + ki + 1}/{total}] {cap.name} {cfg.name}: "
                         f"{rec['total_ms']:.2f} ms (min {rec['total_ms_min']:.2f}, max {rec['total_ms_max']:.2f})"
                         + (f", AO MAE {e:.4f}" if e is not None else ""))
    return records


def summary(records: list[dict], extras: dict | None = None) -> str:
    """Means over the captures per configuration (medians for the within-radius bias, which a single dark
    capture would dominate), as the README quotes them."""
    extras = extras or {}
    caps = list(dict.fromkeys(r["capture"] for r in records))
    r0 = records[0]
    out = [f"### Means over {len(caps)} captures ({r0['width']}x{r0['height']} first, {r0['device']}, "
           f"commit {r0['commit']})\n",
           "| config | AO MAE | GI rel. RMSE | GI bias | GI bias within radius (median) | FLIP | SSIM "
           "| Slices ms | total ms |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- |"]

    def mean(vals, f=statistics.mean):
        vals = [v for v in vals if v is not None]
        return f(vals) if vals else None
    for cfg in dict.fromkeys(r["config"] for r in records):
        rows = [r for r in records if r["config"] == cfg]
        e = {k: mean([r["error"][k] for r in rows]) for k in ERROR_KEYS}
        near = mean([extras.get((r["capture"], cfg), {}).get("near_bias") for r in rows], statistics.median)
        out.append(f"| {cfg} | {_f(e['ao_mae'])} | {_f(e['gi_rel_rmse'])} | {_f(e['gi_bias'])} | {_f(near)} "
                   f"| {_f(e['final_flip'])} | {_f(e['final_ssim'])} "
                   f"| {mean([r['passes'].get('Slices') for r in rows]):.2f} "
                   f"| {mean([r['total_ms'] for r in rows]):.2f} |")
    out.append("")
    return "\n".join(out)


def markdown(records: list[dict], extras: dict | None = None) -> str:
    """The means over captures (summary), then one table per capture: configuration, total and slice-pass
    time, errors, skipped fractions (and, with `extras`, the indirect-light error within the radius)."""
    extras = extras or {}
    out = [summary(records, extras)]
    for cap in dict.fromkeys(r["capture"] for r in records):
        rows = [r for r in records if r["capture"] == cap]
        r0 = rows[0]
        out.append(f"### {cap} ({r0['width']}x{r0['height']}, {r0['device']}, commit {r0['commit']})\n")
        out.append("| config | total ms (min-max) | Slices ms | AO MAE | AO RMSE | GI rel. RMSE | GI bias "
                   "| GI within radius: rel. RMSE, bias | FLIP | SSIM | skipped |")
        out.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for r in rows:
            e = r["error"]
            sk = ", ".join(f"{k} {v:.3f}" for k, v in r["skipped"].items() if v > 0)
            x = extras.get((r["capture"], r["config"]), {})
            near = f"{_f(x.get('near_rel_rmse'))}, {_f(x.get('near_bias'))}" if x else "-"
            out.append(f"| {r['config']} | {r['total_ms']:.2f} ({r['total_ms_min']:.2f}-{r['total_ms_max']:.2f}) "
                       f"| {r['passes'].get('Slices', float('nan')):.2f} | {_f(e['ao_mae'])} | {_f(e['ao_rmse'])} "
                       f"| {_f(e['gi_rel_rmse'])} | {_f(e['gi_bias'])} | {near} | {_f(e['final_flip'])} "
                       f"| {_f(e['final_ssim'])} "
                       f"| {sk or '-'} |")
        out.append("")
    return "\n".join(out)


def _f(v) -> str:
    return "-" if v is None else f"{v:.4f}"


def pareto_plot(records: list[dict], path, title: str = "") -> None:
    """Time against AO error, one point per configuration (means over captures), Pareto front drawn."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pts = {}
    for r in records:
        if r["error"]["ao_mae"] is None or "-noskip-" in r["config"]:
            continue  # twins make no image; skips switched off are measurements, not choices
        pts.setdefault(r["config"], []).append((r["total_ms"], r["error"]["ao_mae"], r["technique"]))
    names = list(pts)
    xs = np.array([np.mean([p[0] for p in pts[n]]) for n in names])
    ys = np.array([np.mean([p[1] for p in pts[n]]) for n in names])
    base = np.array([pts[n][0][2] != "SSILVB" for n in names])
    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    ax.scatter(xs[~base], ys[~base], c="tab:blue", label="SSILVB")
    ax.scatter(xs[base], ys[base], c="tab:red", marker="s", label="baselines (GTAO, HBIL)")
    for n, x, y in zip(names, xs, ys, strict=True):
        ax.annotate(n, (x, y), fontsize=7, xytext=(3, 3), textcoords="offset points")
    order = np.argsort(xs)
    front, best = [], np.inf
    for i in order:
        if ys[i] < best:
            front.append(i)
            best = ys[i]
    ax.plot(xs[front], ys[front], "k--", lw=1, label="Pareto front")
    dev = records[0]["device"] if records else ""
    ax.set_xlabel(f"total GPU time per frame, ms (median; {dev})")
    ax.set_ylabel("AO mean absolute error (mean over captures)")
    ax.set_title(title or "Run time against error")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def roofline_plot(records: list[dict], path) -> None:
    """The slice pass against its fetch-only twin (same fetches, no math), per configuration."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pairs = []
    for cfg in dict.fromkeys(r["config"] for r in records):
        twin = f"{cfg}-fetchonly"
        real = [r["passes"]["Slices"] for r in records if r["config"] == cfg]
        floor = [r["passes"]["Slices"] for r in records if r["config"] == twin]
        if real and floor:
            pairs.append((cfg, float(np.mean(real)), float(np.mean(floor))))
    if not pairs:
        return
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=110)
    y = np.arange(len(pairs))
    ax.barh(y + 0.2, [p[1] for p in pairs], 0.4, label="slice pass")
    ax.barh(y - 0.2, [p[2] for p in pairs], 0.4, label="fetch-only twin (memory floor)")
    ax.set_yticks(y, [f"{p[0]} ({p[1] / p[2]:.2f}x)" for p in pairs])
    ax.set_xlabel(f"Slices pass, ms ({records[0]['device']})")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


__all__ = ["RECORD_KEYS", "markdown", "pareto_plot", "resolve", "roofline_plot", "run_bench"]
