"""`ssilvb regress`: every pass's output against stored goldens.

Goldens live in `tests/goldens/<capture>/<config>/` as one half-float EXR per render target and `final.exr`,
plus `golden.json` (the pass timings, device and commit they were made with). Only `--update` writes them.

A texture regresses when its mean absolute difference exceeds MEAN_TOLERANCE, or when more than
PIXEL_FRACTION of its pixels differ by more than PIXEL_TOLERANCE in any channel. The tolerances come from
measurement on the bundled captures (README, "Regression"): runs are bit-identical on one driver; swapping
the fast acos for the library one, as another driver's transcendentals would, moves a texture's mean by at
most 4e-5 and its worst pixel by 0.031; one-line changes to the algorithm (thickness factor, first step,
depth-mip offset, denoiser depth sigma) move the most-changed texture's mean by 7e-4 to 1.7e-2.
"""
from __future__ import annotations

import html
import json
import shutil
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..capture import Capture
from ..errors import HarnessError
from ..gpu import Device
from ..io import read_image, write_image, write_text
from ..run import DEFAULT_EFFECT, REPO, commit, run_effect

GOLDENS = REPO / "tests" / "goldens"
MEAN_TOLERANCE = 4e-4
PIXEL_TOLERANCE = 0.05
PIXEL_FRACTION = 0.01


@dataclass
class Row:
    capture: str
    config: str
    texture: str
    mean: float
    worst: float
    fraction: float   # of pixels beyond PIXEL_TOLERANCE
    ok: bool
    note: str = ""


def configs() -> dict[str, dict]:
    """`default` (the effect's own defaults) and the quality presets other than the default one."""
    from .. import fx
    from ..bench.configs import quality_presets
    from ..run import INCLUDE_DIRS
    out = {"default": {}}
    default_q = fx.load_effect(DEFAULT_EFFECT, fx.reshade_macros(64, 64), INCLUDE_DIRS).uniforms[
        "SSILVB_Quality"].default[0]
    for name, index in quality_presets().items():
        if index != default_q:
            out[name] = {"SSILVB_Quality": str(index)}
    return out


def plan(captures: list[Capture], goldens: Path | None = None) -> list[tuple[Capture, str, dict]]:
    """Every capture with the default settings, and the other quality presets where the goldens hold them
    (`goldens` given: a comparison, so `regress captures/pole` checks what pole's goldens hold); to make goldens
    (`goldens` None), the first capture by name takes the other quality presets."""
    cfg = configs()
    first = min(c.name for c in captures) if captures else None
    out = []
    for cap in captures:
        for name, uniforms in cfg.items():
            if name == "default" or (cap.name == first if goldens is None else (goldens / cap.name / name).is_dir()):
                out.append((cap, name, uniforms))
    return out


def compare(out: np.ndarray, golden: np.ndarray, half: bool = True) -> tuple[float, float, float]:
    if out.shape != golden.shape:
        return float("inf"), float("inf"), 1.0
    # A half-float golden is compared with what half floats can hold of the output.
    d = np.abs((out.astype(np.float16).astype(np.float32) if half else out) - golden)
    d = np.nan_to_num(d, nan=np.inf)
    per_px = d.reshape(d.shape[0], d.shape[1], -1).max(axis=-1)
    return float(d.mean()), float(d.max()), float((per_px > PIXEL_TOLERANCE).mean())


def regress(captures: list[Capture], effect=DEFAULT_EFFECT, goldens: Path = GOLDENS, update: bool = False,
            report: Path | None = None, device: str = "auto", progress=print) -> list[Row]:
    rows: list[Row] = []
    sections = []
    with Device(device) as dev:
        for cap, name, uniforms in plan(captures, None if update else Path(goldens)):
            res = run_effect(cap, effect, None, {}, uniforms, dev, repeat=3, warmup=1)
            folder = Path(goldens) / cap.name / name
            meta_path = folder / "golden.json"
            if update:
                if folder.exists():
                    shutil.rmtree(folder)
                for tex, data in res.outputs.items():
                    write_image(folder / f"{tex}.exr", data, "auto")  # half floats where they hold the data
                where = Path(effect).resolve()
                meta = {"device": res.device["name"], "passes_ms": res.pass_ms, "commit": commit(),
                        "effect": str(where.relative_to(REPO)) if where.is_relative_to(REPO) else str(effect)}
                write_text(meta_path, json.dumps(meta, indent=1) + "\n")
                progress(f"{cap.name} {name}: goldens written to {folder}")
                continue
            if not meta_path.is_file():
                raise HarnessError(f"{folder}: no goldens (run `ssilvb regress --update` to make them)")
            gmeta = json.loads(meta_path.read_text())
            expected = {p.stem for p in folder.glob("*.exr")}
            for tex in sorted(set(res.outputs) | expected):
                if tex not in res.outputs:
                    rows.append(Row(cap.name, name, tex, float("inf"), float("inf"), 1.0, False, "no longer written"))
                    continue
                if tex not in expected:
                    rows.append(Row(cap.name, name, tex, float("inf"), float("inf"), 1.0, False, "no golden"))
                    continue
                golden = read_image(folder / f"{tex}.exr")
                mean, worst, frac = compare(res.outputs[tex], golden.pixels, golden.pixel_type == "half")
                ok = mean <= MEAN_TOLERANCE and frac <= PIXEL_FRACTION
                rows.append(Row(cap.name, name, tex, mean, worst, frac, ok))
                if report is not None and (not ok or tex == "final"):  # images: the frame, and what regressed
                    sections.append(_section(report, cap, name, tex, res.outputs[tex], golden.pixels, rows[-1]))
            timing = "  ".join(f"{p} {res.pass_ms[p]:.2f} ms (golden {gmeta['passes_ms'].get(p, float('nan')):.2f})"
                               for p in res.pass_ms)
            bad = [r for r in rows if r.capture == cap.name and r.config == name and not r.ok]
            progress(f"{cap.name} {name}: {'REGRESSED ' + ', '.join(r.texture for r in bad) if bad else 'ok'}; "
                     f"{timing}" + ("" if gmeta.get("device") == res.device["name"]
                                    else f" [goldens from {gmeta.get('device')}]"))
    if report is not None and not update:
        _write_report(report, rows, sections)
    return rows


def _section(report: Path, cap: Capture, config: str, tex: str, out: np.ndarray, golden: np.ndarray, row: Row) -> str:
    """Images for one texture: input, output, golden, error map (|difference| x 16)."""
    d = report / cap.name / config
    def rgb(a):
        a = a[..., :3] if a.shape[-1] >= 3 else np.repeat(a[..., :1], 3, axis=-1)
        return a
    write_image(d / "input.png", cap.colour)
    write_image(d / f"{tex}.out.png", rgb(out))
    if golden.shape == out.shape:
        write_image(d / f"{tex}.golden.png", rgb(golden))
        err = np.abs(out - golden).reshape(out.shape[0], out.shape[1], -1).max(axis=-1)
        write_image(d / f"{tex}.error.png", np.repeat(np.clip(err * 16, 0, 1)[..., None], 3, axis=-1))
    rel = f"{cap.name}/{config}"
    status = "ok" if row.ok else "REGRESSED"
    return (f"<h3>{html.escape(cap.name)} / {html.escape(config)} / {html.escape(tex)}: {status} "
            f"(mean {row.mean:.5f}, max {row.worst:.4f}, {100 * row.fraction:.2f} % of pixels beyond "
            f"{PIXEL_TOLERANCE})</h3><p>" + "".join(
                f'<img src="{rel}/{f}" title="{f}"> ' for f in
                ("input.png", f"{tex}.out.png", f"{tex}.golden.png", f"{tex}.error.png")) + "</p>")


def _write_report(report: Path, rows: list[Row], sections: list[str]) -> None:
    table = "".join(f"<tr><td>{html.escape(r.capture)}</td><td>{html.escape(r.config)}</td>"
                    f"<td>{html.escape(r.texture)}</td><td>{r.mean:.5f}</td><td>{r.worst:.4f}</td>"
                    f"<td>{100 * r.fraction:.2f}</td><td>{'ok' if r.ok else 'REGRESSED ' + r.note}</td></tr>"
                    for r in rows)
    page = ("<!doctype html><meta charset=utf-8><title>ssilvb regress</title>"
            "<style>img{image-rendering:pixelated;width:320px} td,th{padding:2px 8px}</style>"
            f"<h1>ssilvb regress</h1><p>Tolerances: mean |difference| &le; {MEAN_TOLERANCE}, at most "
            f"{100 * PIXEL_FRACTION:g} % of pixels beyond {PIXEL_TOLERANCE}. Images: input, output, golden, "
            "error map (|difference| &times; 16), for the final frame and every texture that regressed.</p>"
            "<table><tr><th>capture</th><th>config</th><th>texture</th><th>mean</th><th>max</th>"
            f"<th>% beyond</th><th>verdict</th></tr>{table}</table>" + "".join(sections))
    write_text(report / "index.html", page)
