"""`ssilvb preset create`: a game's preset from frames of the game, in three files a user installs.

    ssilvb preset create presets/games/MyGame CAPTURE ... --eye-height 1.7 --budget-ms 45

1. `calibrate` infers the depth settings, FOV, far and near plane the frames share (one game, one camera) and
   refuses to go on where it cannot tell one (it names the flag that would supply it).
2. `tune` chooses the most accurate configuration that fits the budget over those frames, with the inferred
   settings in place of the frames' own (a game's frames have none).
3. The folder gets `SSILVB.ini` (a ReShadePreset.ini fragment: SSILVB's technique, its camera and quality;
   select it in ReShade or merge it into a preset with `ssilvb preset merge`), `depth-settings.ini` (the
   global depth settings, in ReShade.ini's own format: `ssilvb preset depth --from` puts them into the
   user's ReShade.ini), `calibration.json` (every inferred value with its confidence and evidence) and
   `README.md` (what was measured and how to install it).
"""
from __future__ import annotations

import dataclasses
import json
import shutil
import tempfile
from pathlib import Path

from .capture import load_capture
from .capture.calibrate import FAR_KEY, calibrate, load_frame
from .capture.format import macro_text
from .errors import HarnessError
from .io import write_text
from .preset import RESHADE_INI_SECTION, join_definitions

FILES = ("SSILVB.ini", "depth-settings.ini", "calibration.json", "README.md")


def create(out: Path, captures: list[str], budget_ms: float, eye_height: float | None = None,
           known_distance=None, fov: float | None = None, budget_model: str | None = None, repeat: int = 3,
           device: str = "auto", overwrite: bool = False, progress=print, near: float | None = None) -> Path:
    from .bench.tune import tune
    out = Path(out)
    if out.exists() and not overwrite:
        raise HarnessError(f"{out}: already exists (--overwrite replaces it)")
    if out.exists() and not out.is_dir():
        raise HarnessError(f"{out}: not a folder")
    frames = [load_frame(c) for c in captures]
    result = calibrate(frames, eye_height, known_distance, fov, progress=lambda m: progress(f"calibrate: {m}"),
                       near=near)
    settings = _agreed(result, [f.name for f in frames])
    caps = []
    for folder in captures:
        cap = load_capture(folder, require_camera=False)
        caps.append(dataclasses.replace(cap, camera=dict(settings["camera"]),
                                        reshade_depth=dict(settings["reshade_depth"])))
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        cfg, summary = tune(caps, budget_ms, tmp / "SSILVB.ini", repeat=repeat, device=device,
                            progress=progress, budget_model=budget_model)
        depth = join_definitions({k: macro_text(v) for k, v in settings["reshade_depth"].items()})
        write_text(tmp / "depth-settings.ini", f"[{RESHADE_INI_SECTION}]\nPreprocessorDefinitions={depth}\n")
        write_text(tmp / "calibration.json", json.dumps(result.json(), indent=2) + "\n")
        write_text(tmp / "README.md", _readme(out, captures, depth, result, cfg, summary, budget_ms,
                                              budget_model, eye_height, known_distance, fov))
        if out.exists():
            shutil.rmtree(out)
        tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return out


def _agreed(result, names: list[str]) -> dict:
    """The settings every frame agrees on; an error naming what is unknown or disputed."""
    need = ["camera.fov_y_degrees", "camera.near", f"reshade_depth.{FAR_KEY}"]
    flags = [k for k in result.frames[names[0]] if k.startswith("reshade_depth.") and k not in need]
    out: dict = {"camera": {}, "reshade_depth": {}}
    for key in flags + need:
        decisive = {n: result.frames[n][key] for n in names}
        known = {n: f for n, f in decisive.items() if f.value is not None}
        if not known:
            hint = {"camera.fov_y_degrees": "--fov, or --near with --eye-height",
                    "camera.near": "--eye-height or --known-distance"}.get(key)
            why = next(iter(decisive.values())).evidence
            raise HarnessError(f"calibrate could not tell {key} from these frames ({why})"
                               + (f": give {hint}" if hint else ": add frames with right angles at several depths"))
        firm = {n: f.value for n, f in known.items() if not f.immaterial}
        values = set(firm.values()) or {next(iter(known.values())).value}
        if len(values) > 1:
            raise HarnessError(f"the frames disagree on {key} ({', '.join(f'{n}: {v}' for n, v in firm.items())}): "
                               "are they from one game, with one depth setting?")
        section, k = key.split(".", 1)
        out[section][k] = values.pop()
    far = out["reshade_depth"][FAR_KEY]
    if far < 1e6:
        out["camera"]["far"] = float(f"{far * out['camera']['near']:.4g}")
    return out


def _readme(out, captures, depth, result, cfg, summary, budget_ms, budget_model, eye_height, known, fov):
    name = Path(out).name
    args = " ".join(str(c) for c in captures)
    given = (f" --eye-height {eye_height:g}" if eye_height else "")
    given += f" --known-distance {known[0]:g} {known[1]:g} {known[2]:g}" if known else ""
    given += f" --fov {fov:g}" if fov else ""
    model = f" --budget-model {budget_model}" if budget_model else ""
    first = next(iter(result.frames.values()))
    rows = "\n".join(f"| `{k}` | {f.value if f.value is not None else 'unknown'} | {f.confidence:.2f} | {f.evidence} |"
                     for k, f in first.items())
    times = "\n".join(f"| `{s['config'].name}` | {s['ms']:.2f} | "
                      f"{'-' if s['error'] is None else format(s['error'], '.4f')} |" for s in summary)
    return f"""# {name}: SSILVB settings for one game

Made from {len(captures)} frame{'s' if len(captures) > 1 else ''} of the game by

```sh
ssilvb preset create {out} {args}{given} --budget-ms {budget_ms:g}{model}
```

## Install

1. Depth settings, for every depth effect: in the game's `ReShade.ini`, under `[{RESHADE_INI_SECTION}]`,
   `PreprocessorDefinitions` must hold `{depth}`. `ssilvb preset depth --reshade-ini PATH/ReShade.ini
   --from depth-settings.ini --write` sets them and keeps every other setting; without `--write` it tells
   what is missing or wrong, also in a preset that overrides them.
2. SSILVB's settings: select `SSILVB.ini` in ReShade's preset list (this enables SSILVB only), or merge it into
   the preset you play with: `ssilvb preset merge SSILVB.ini PATH/YourPreset.ini` (your other effects,
   their order and hotkeys stay).

## What calibrate measured (from the first frame; the FOV, far and near plane from all of them)

| setting | value | confidence | evidence |
| --- | --- | --- | --- |
{rows}

## What tune chose: `{cfg.name}`

Budget {budget_ms:g} ms ({f'modelled on {budget_model} at 1080p' if budget_model else 'on the device tune ran on'}).

| configuration | ms | mean final FLIP |
| --- | --- | --- |
{times}
"""
