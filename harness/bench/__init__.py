"""`ssilvb bench`: run time against error, for each configuration over each capture with references.

A record per (capture, configuration), with exactly the keys of RECORD_KEYS (documented in README.md):
per-pass GPU milliseconds (medians of `repeat` timed runs after one warm-up), total time with its min and
max, errors against the capture's references (null where it has none), and what each skip skipped,
measured in a second, untimed run compiled with SSILVB_DEBUG 1.
"""
from __future__ import annotations

import statistics
import time

import numpy as np

from ..capture import Capture
from ..capture.calibrate import view_depth
from ..gpu import Device
from ..io import LUMA, to_linear, to_srgb
from ..metrics import ao_errors, ao_noise, flip, relative_errors, ssim
from ..run import commit, run_effect
from .configs import Config, resolve

RECORD_KEYS = ("capture", "config", "technique", "device", "commit", "width", "height", "passes", "total_ms",
               "total_ms_min", "total_ms_max", "error", "skipped")
ERROR_KEYS = ("ao_mae", "ao_rmse", "ao_noise", "gi_rel_rmse", "gi_bias", "gi_bias_visible", "final_flip",
              "final_ssim", "ambient_share_mae", "albedo_mae", "frame_removed", "frame_added")
SKIP_KEYS = ("sky_pixels", "tiny_radius_pixels", "fullmask_samples", "offscreen_samples", "nonew_samples")


def _linear(cap: Capture, presented: np.ndarray) -> np.ndarray:
    """What the effect presents (display-encoded for an SDR capture) in linear light."""
    return to_linear(presented) if cap.colour_encoding == "srgb" else presented


def _errors(cap: Capture, res) -> dict:
    """Errors of the results the effect declares (res.result) against the capture's references."""
    err = dict.fromkeys(ERROR_KEYS)
    ao = res.result("ao")
    if "ao" in cap.references and ao is not None:
        err.update(ao_errors(ao, cap.references["ao"]))
        if "ao_sigma" in cap.references:
            z = view_depth(cap.depth, cap.reshade_depth, cap.camera.get("near", 1.0))  # scale-free use
            err["ao_noise"] = ao_noise(ao, cap.references["ao"], cap.references["ao_sigma"], z)
    indirect = res.result("indirect")
    if "indirect" in cap.references and indirect is not None:
        err.update(relative_errors(indirect, cap.references["indirect"]))
        # Against the share of the bounce that surfaces the frame shows (`ssilvb capture bounce --write`): all
        # any screen-space method can gather, so 0 is that bound.
        visible = cap.reference_info["indirect"].get("sources", {}).get("visible")
        if visible and err["gi_bias"] is not None:
            err["gi_bias_visible"] = (1.0 + err["gi_bias"]) / visible - 1.0
    if "final" in cap.references and ao is not None:  # an effect that makes an image (not a fetch-only twin)
        ref = cap.references["final"]
        out = res.outputs["final"][..., :3]
        err["final_flip"] = flip(ref, _linear(cap, out))
        err["final_ssim"] = ssim(to_srgb(ref), out if cap.colour_encoding == "srgb" else to_srgb(out))
    return err


def _estimates(cap: Capture, cfg: Config, dev: Device, res, cache: dict) -> dict:
    """The accurate composite's estimates (the effect's declared debug views "ambient_share" and "albedo")
    against the references: the ambient share's mean absolute error as a fraction of the frame's mean linear
    colour, and the albedo's mean absolute error, over the pixels with a surface. They depend on the frame and
    the lighting settings, not on the quality: one untimed run per view, shared by configurations that agree
    on everything else."""
    refs = cap.references
    if res.result("ao") is None or "albedo" not in refs or "presented_ambient" not in refs or \
            not {"ambient_share", "albedo"} <= set(res.views):
        return {}
    lighting = {k: v for k, v in cfg.uniforms.items() if not k.startswith(("SSILVB_Quality", "SSILVB_Custom"))}
    key = (cap.name, str(cfg.effect), str(cfg.preset), tuple(sorted(cfg.defines.items())),
           tuple(sorted(lighting.items())))
    if key not in cache:
        surface = refs["albedo"][..., 0] >= 0
        frame = _linear(cap, cap.colour)[surface].mean()
        est = {}
        for view, ref_key, out_key in (("ambient_share", "presented_ambient", "ambient_share_mae"),
                                       ("albedo", "albedo", "albedo_mae")):
            uniform, value = res.views[view]
            r = run_effect(cap, cfg.effect, cfg.preset, cfg.defines, {**cfg.uniforms, uniform: str(value)}, dev,
                           repeat=1, warmup=0)
            d = np.abs(_linear(cap, r.outputs["final"][..., :3])[surface] - refs[ref_key][surface]).mean()
            est[out_key] = float(d / max(frame, 1e-12) if view == "ambient_share" else d)
        cache[key] = est
    return cache[key]


def _frame_terms(cap: Capture, cfg: Config, dev: Device, res) -> dict:
    """What the composite did to the frame, split in two and each against the truth's, as ratios of summed
    luminance over the pixels with a surface: `frame_removed`, the light it took away (the presented colour less
    the frame it makes without the bounce, the effect's declared view "without_bounce") over the ambient light the
    truth takes away (`presented_ambient` - `ambient`); `frame_added`, the bounce (its frame less that one) over
    the truth's (`albedo` x `indirect`). Below 1: too little; the frame's error is their balance. One untimed
    run, at the configuration's quality (the bounce depends on it)."""
    refs = cap.references
    if "without_bounce" not in res.views or res.outputs.get("final") is None or \
            not {"presented_ambient", "ambient", "albedo", "indirect"} <= set(refs):
        return {}
    uniform, value = res.views["without_bounce"]
    bare = run_effect(cap, cfg.effect, cfg.preset, cfg.defines, {**cfg.uniforms, uniform: str(value)}, dev,
                      repeat=1, warmup=0, technique=cfg.technique_name)
    surface = refs["albedo"][..., 0] >= 0
    frame, out, out0 = (_linear(cap, x[..., :3])[surface] @ LUMA
                        for x in (cap.colour, res.outputs["final"], bare.outputs["final"]))
    removed = (refs["presented_ambient"] - refs["ambient"])[surface] @ LUMA
    added = (refs["albedo"] * refs["indirect"])[surface] @ LUMA

    def ratio(a, b):
        return float(a.sum() / b.sum()) if b.sum() > 1e-6 * surface.sum() else None
    return {"frame_removed": ratio(frame - out0, removed), "frame_added": ratio(out - out0, added)}


def _skipped(cap: Capture, cfg: Config, dev: Device) -> dict:
    """Fractions skipped by each skip path, from the counters the effect declares when compiled with
    SSILVB_DEBUG 1 (a fetch-only twin skips only the sky: its other counters stay 0)."""
    if cfg.outputs:  # a foreign effect: no SSILVB counters
        return {}
    res = run_effect(cap, cfg.effect, cfg.preset, {**cfg.defines, "SSILVB_DEBUG": "1"}, cfg.uniforms, dev,
                     repeat=1, warmup=0)
    return {k: float(res.result(k).mean()) for k in SKIP_KEYS if res.result(k) is not None}


def _near(cap: Capture, res) -> dict:
    """Indirect light against the within-radius reference: the method's own error, without the radius's.
    Not part of the JSON records (their keys are fixed); the Markdown tables show it."""
    indirect = res.result("indirect")
    if "indirect_near" not in cap.references or indirect is None:
        return {}
    e = relative_errors(indirect, cap.references["indirect_near"])
    return {"near_rel_rmse": e["gi_rel_rmse"], "near_bias": e["gi_bias"]}


def run_bench(captures: list[Capture], configs: list[Config], repeat: int = 5, device: str = "auto",
              progress=print, skips: bool = True, extras: dict | None = None, done: list[dict] | None = None,
              on_record=None) -> list[dict]:
    """One record per (capture, configuration). `extras`, when given, receives figures outside the record
    schema, by (capture, configuration): the indirect-light error against the within-radius reference.
    `done`: records of an interrupted bench to keep (their pairs are not run again); `on_record(records)` is
    called after each new record, so that a caller can save what is measured as it is."""
    records = []
    rev = commit()
    cache: dict = {}
    kept = {(r["capture"], r["config"]): r for r in done or []}
    t_start, n_new = time.perf_counter(), 0
    with Device(device) as dev:
        total = len(captures) * len(configs)
        todo = sum((c.name, k.name) not in kept for c in captures for k in configs)
        for ci, cap in enumerate(captures):
            for ki, cfg in enumerate(configs):
                if (cap.name, cfg.name) in kept:
                    records.append(kept[(cap.name, cfg.name)])
                    continue
                res = run_effect(cap, cfg.effect, cfg.preset, cfg.defines, cfg.uniforms, dev, repeat=repeat,
                                 warmup=1, technique=cfg.technique_name)
                res.declared.update(cfg.outputs)  # where a foreign effect's results are (bench --configs X.fx#...)
                totals = res.total_ms
                rec = {
                    "capture": cap.name, "config": cfg.name, "technique": cfg.technique,
                    "device": res.device["name"], "commit": rev, "width": cap.width, "height": cap.height,
                    "passes": res.pass_ms, "total_ms": statistics.median(totals), "total_ms_min": min(totals),
                    "total_ms_max": max(totals), "error": _errors(cap, res),
                    "skipped": _skipped(cap, cfg, dev) if skips else {},
                }
                rec["error"].update(_estimates(cap, cfg, dev, res, cache) if skips else {})
                rec["error"].update(_frame_terms(cap, cfg, dev, res) if skips else {})
                records.append(rec)
                if extras is not None:
                    extras[(cap.name, cfg.name)] = _near(cap, res)
                if on_record is not None:
                    on_record(records)
                n_new += 1
                left = (time.perf_counter() - t_start) / n_new * (todo - n_new)
                e = rec["error"]["ao_mae"]
                progress(f"[{ci * len(configs) + ki + 1}/{total}] {cap.name} {cfg.name}: "
                         f"{rec['total_ms']:.2f} ms (min {rec['total_ms_min']:.2f}, max {rec['total_ms_max']:.2f})"
                         + (f", AO MAE {e:.4f}" if e is not None else "")
                         + (f"; about {_duration(left)} left" if n_new < todo else ""))
    return records


def _duration(seconds: float) -> str:
    return f"{seconds:.0f} s" if seconds < 90 else f"{seconds / 60:.0f} min"


def _off_ratio(records: list[dict], rows: list[dict]) -> float | None:
    """Mean final FLIP of `rows` over the mean of the untouched frame's (`off`) on the same captures."""
    off = {r["capture"]: r["error"]["final_flip"] for r in records if r["config"] == "off"}
    pairs = [(r["error"]["final_flip"], off[r["capture"]]) for r in rows
             if r["error"]["final_flip"] is not None and off.get(r["capture"]) is not None]
    return sum(a for a, _ in pairs) / sum(b for _, b in pairs) if pairs and sum(b for _, b in pairs) > 0 else None


def summary(records: list[dict], extras: dict | None = None) -> str:
    """Means over the captures per configuration (medians for the within-radius bias, which a single dark
    capture would dominate), as the README quotes them; FLIP / off is the mean final FLIP over the mean of the
    untouched frame's on the same captures (below 1: the effect brings the frame closer to the truth)."""
    extras = extras or {}
    caps = list(dict.fromkeys(r["capture"] for r in records))
    r0 = records[0]
    out = [f"### Means over {len(caps)} captures ({r0['width']}x{r0['height']} first, {r0['device']}, "
           f"commit {r0['commit']})\n",
           "| config | AO MAE | GI rel. RMSE | GI bias | GI bias (median): unbounded, against what the frame shows, "
           "within radius | FLIP | FLIP / off | SSIM | ambient share MAE | albedo MAE | frame (median): light "
           "removed, bounce added, of the truth's | Slices ms | total ms |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    boards = list(dict.fromkeys(b for r in records for b in r.get("modelled", {})))
    if boards:  # modelled GPU time at 1080p (harness.isa.model): the slice pass and the whole technique
        out[1] += "".join(f" {b} Slices ms (model) | {b} total ms (model) |" for b in boards)
        out[2] += " --- | --- |" * len(boards)

    def mean(vals, f=statistics.mean):
        vals = [v for v in vals if v is not None]
        return f(vals) if vals else None
    for cfg in dict.fromkeys(r["config"] for r in records):
        rows = [r for r in records if r["config"] == cfg]

        def e(k, rows=rows):
            return mean([r["error"][k] for r in rows])
        near = mean([extras.get((r["capture"], cfg), {}).get("near_bias") for r in rows], statistics.median)
        medians = ", ".join(_f(mean([r["error"].get(k) for r in rows], statistics.median), 3)
                            for k in ("gi_bias", "gi_bias_visible")) + f", {_f(near, 3)}"
        terms = ", ".join(_f(mean([r["error"].get(k) for r in rows], statistics.median), 3)
                          for k in ("frame_removed", "frame_added"))
        out.append(f"| {cfg} | {_f(e('ao_mae'))} | {_f(e('gi_rel_rmse'))} | {_f(e('gi_bias'))} | {medians} "
                   f"| {_f(e('final_flip'))} | {_f(_off_ratio(records, rows), 3)} | {_f(e('final_ssim'))} "
                   f"| {_f(e('ambient_share_mae'))} | {_f(e('albedo_mae'))} | {terms} "
                   f"| {mean([r['passes'].get('Slices') for r in rows]):.2f} "
                   f"| {mean([r['total_ms'] for r in rows]):.2f} |"
                   + "".join(f" {_f(mean([r['modelled'][b]['slices_ms'] for r in rows if 'modelled' in r]), 3)} "
                             f"| {_f(mean([r['modelled'][b]['ms'] for r in rows if 'modelled' in r]), 3)} |"
                             for b in boards))
    out.append("")
    return "\n".join(out)


def markdown(records: list[dict], extras: dict | None = None) -> str:
    """The means over captures (summary), then one table per capture: configuration, total and slice-pass
    time, errors (FLIP also against the untouched frame's), skipped fractions (and, with `extras`, the
    indirect-light error within the radius)."""
    extras = extras or {}
    out = [summary(records, extras)]
    for cap in dict.fromkeys(r["capture"] for r in records):
        rows = [r for r in records if r["capture"] == cap]
        r0 = rows[0]
        out.append(f"### {cap} ({r0['width']}x{r0['height']}, {r0['device']}, commit {r0['commit']})\n")
        out.append("| config | total ms (min-max) | Slices ms | AO MAE | AO RMSE | GI rel. RMSE | GI bias "
                   "| GI within radius: rel. RMSE, bias | FLIP | FLIP / off | SSIM | ambient share MAE | albedo MAE "
                   "| frame: light removed, bounce added, of the truth's | skipped |")
        out.append("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
        for r in rows:
            e = r["error"]
            sk = ", ".join(f"{k} {v:.3f}" for k, v in r["skipped"].items() if v > 0)
            x = extras.get((r["capture"], r["config"]), {})
            near = f"{_f(x.get('near_rel_rmse'))}, {_f(x.get('near_bias'))}" if x else "-"
            out.append(f"| {r['config']} | {r['total_ms']:.2f} ({r['total_ms_min']:.2f}-{r['total_ms_max']:.2f}) "
                       f"| {r['passes'].get('Slices', float('nan')):.2f} | {_f(e['ao_mae'])} | {_f(e['ao_rmse'])} "
                       f"| {_f(e['gi_rel_rmse'])} | {_f(e['gi_bias'])} | {near} | {_f(e['final_flip'])} "
                       f"| {_f(_off_ratio(records, [r]), 3)} | {_f(e['final_ssim'])} "
                       f"| {_f(e.get('ambient_share_mae'))} | {_f(e.get('albedo_mae'))} "
                       f"| {_f(e.get('frame_removed'), 3)}, {_f(e.get('frame_added'), 3)} | {sk or '-'} |")
        out.append("")
    return "\n".join(out)


def _f(v, digits: int = 4) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def _front(xs: np.ndarray, ys: np.ndarray) -> list[int]:
    """Indices of the points no other point beats in both time and error, by time."""
    front, best = [], np.inf
    for i in np.argsort(xs):
        if ys[i] < best:
            front.append(int(i))
            best = ys[i]
    return front


def _scatter(ax, names, xs, ys, base, ylabel: str) -> None:
    """One panel: the configurations, the Pareto front, and a label on each point not crowded by a labelled one."""
    ax.scatter(xs[~base], ys[~base], c="tab:blue", label="SSILVB")
    ax.scatter(xs[base], ys[base], c="tab:red", marker="s", label="baselines (GTAO, HBIL)")
    front = _front(xs, ys)
    ax.plot(xs[front], ys[front], "k--", lw=1, label="Pareto front")
    span = np.array([np.ptp(xs) or 1.0, np.ptp(ys) or 1.0])
    placed = []
    for i in sorted(range(len(names)), key=lambda i: (i not in front, not base[i], i)):
        at = np.array([xs[i], ys[i]]) / span
        if all(np.abs(at - q).max() > 0.035 for q in placed):
            ax.annotate(names[i], (xs[i], ys[i]), fontsize=7, xytext=(3, 3), textcoords="offset points")
            placed.append(at)
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)


def pareto_plot(records: list[dict], path, title: str = "") -> None:
    """Time against error, one point per configuration (means over captures), Pareto fronts drawn: the AO
    buffer's error, and, where the run includes the untouched frame (`off`), the final frame's FLIP over its."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rows = {}
    for r in records:
        if r["error"]["ao_mae"] is None and r["error"]["final_flip"] is None or "-noskip-" in r["config"]:
            continue  # twins make no image; skips switched off are measurements, not choices
        rows.setdefault(r["config"], []).append(r)
    names = list(rows)
    xs = np.array([np.mean([r["total_ms"] for r in rows[n]]) for n in names])
    base = np.array([rows[n][0]["technique"] != "SSILVB" for n in names])
    ao = [n for n in names if all(r["error"]["ao_mae"] is not None for r in rows[n])]
    ratio = {n: _off_ratio(records, rows[n]) for n in names if n != "off"}
    flip = [n for n in names if ratio.get(n) is not None]
    panels = [p for p in (("ao", ao), ("flip", flip)) if p[1]]
    fig, axes = plt.subplots(1, len(panels), figsize=(7 * len(panels), 5), dpi=110, squeeze=False)
    for ax, (kind, keep) in zip(axes[0], panels, strict=True):
        idx = [names.index(n) for n in keep]
        if kind == "ao":
            ys = np.array([np.mean([r["error"]["ao_mae"] for r in rows[n]]) for n in keep])
            _scatter(ax, keep, xs[idx], ys, base[idx], "AO mean absolute error (mean over captures)")
        else:
            ys = np.array([ratio[n] for n in keep])
            _scatter(ax, keep, xs[idx], ys, base[idx], "final frame's FLIP / the untouched frame's (below 1: closer)")
            ax.axhline(1.0, color="grey", lw=1)
        ax.set_xlabel(f"total GPU time per frame, ms (median; {records[0]['device']})")
    axes[0][0].legend(fontsize=8)
    fig.suptitle(title or "Run time against error")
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
