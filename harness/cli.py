"""`ssilvb`: argument parsing and exit codes only; the work is in the harness API."""
from __future__ import annotations

import argparse
import math
import subprocess
import sys
from pathlib import Path

from .errors import HarnessError

EXIT_ERROR = 2


def _size(text: str) -> tuple[int, int]:
    """--size WxH: two integers from 1 to 8192 (captures allow at most 8192 x 8192)."""
    parts = str(text).lower().split("x")
    if len(parts) != 2 or not all(p.isdigit() for p in parts) or not all(1 <= int(p) <= 8192 for p in parts):
        raise HarnessError(f"--size {text!r}: expected WIDTHxHEIGHT, each from 1 to 8192 (e.g. 960x540)")
    return int(parts[0]), int(parts[1])


def _pairs(items: list[str], flag: str) -> dict[str, str]:
    """NAME=VALUE pairs. `-D NAME` alone defines NAME as 1 (as a C compiler does); `--set` needs a value, and
    `-D` may not redefine a macro ReShade itself defines (BUFFER_WIDTH and the like: the result would be wrong)."""
    from .fx import reshade_macros
    builtin = set(reshade_macros(1, 1)) | {"BUFFER_COLOR_BIT_DEPTH"}
    out = {}
    for item in items or []:
        name, eq, value = item.partition("=")
        if not name or (flag == "--set" and not eq):
            raise HarnessError(f"{flag} {item!r}: expected NAME=VALUE")
        if flag == "-D" and name in builtin:
            raise HarnessError(f"-D {item!r}: {name} is defined by ReShade itself (from the frame and the host) "
                               "and cannot be set")
        out[name] = value if eq else "1"
    return out


def _positive(text: str) -> int:
    """--repeat N: a whole number of timed runs, at least 1."""
    if not str(text).isdigit() or int(text) < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: expected a whole number of runs, at least 1")
    return int(text)


def cmd_run(a) -> int:
    from .capture import find_captures, load_capture
    from .run import REPO, run_effect, write_outputs
    folders = [Path(c) for c in a.captures] or find_captures(REPO / "captures")
    if not folders:
        raise HarnessError("no captures given and none found under captures/")
    defines, values = _pairs(a.define, "-D"), _pairs(a.set, "--set")
    caps = [load_capture(f) for f in folders]  # every capture checked before any output is written
    outs = _output_folders(caps, Path(a.out))
    reported = 0
    for i, (cap, out) in enumerate(zip(caps, outs, strict=True), 1):
        res = run_effect(cap, a.effect, a.preset, defines, values, a.device, repeat=a.repeat,
                         validation=a.validation, include_dirs=_includes(a), reshade_ini=a.reshade_ini,
                         technique=a.technique, frames=a.frames, frame_ms=a.frame_ms)
        write_outputs(res, out, a.effect)
        passes = "  ".join(f"{k} {v:.2f}" for k, v in res.pass_ms.items())
        over = sum(res.harness_ms.get(k, 0) for k in ("setup", "upload", "readback"))
        print(f"[{i}/{len(folders)}] {cap.name} {cap.width}x{cap.height} on {res.device['name']}: "
              f"GPU ms (median of {len(res.timings)}) {passes}  total {sum(res.pass_ms.values()):.2f}; "
              f"harness setup+upload+readback {over:.0f} ms, compile {res.harness_ms['compile']:.0f} ms -> {out}")
        for m in res.validation:
            print(f"  validation: {m}", file=sys.stderr)
        reported += len(res.validation)
        for m in res.warnings:
            print(f"  warning: {m}", file=sys.stderr)
    if reported:  # the layer found the effect or the harness doing something Vulkan forbids
        print(f"ssilvb: the validation layer reported {reported} message(s)", file=sys.stderr)
        return 1
    return 0


def _output_folders(caps: list, out: Path) -> list[Path]:
    """One folder per capture under `out`, named after it; same-named captures of different sizes get the size
    appended (captures/demo-room and captures/bench/demo-room). Never a capture's own folder or one inside it;
    `out` must be a folder or creatable as one."""
    import os
    if out.exists() and not out.is_dir():
        raise HarnessError(f"--out {out}: a file is there, not a folder")
    base = out.absolute()
    while not base.exists():  # nothing is created before the run: the nearest existing folder must take it
        base = base.parent
    if not base.is_dir() or not os.access(base, os.W_OK | os.X_OK):
        why = "not a folder" if not base.is_dir() else "not writable"
        raise HarnessError(f"--out {out}: cannot be created ({base} is {why})")
    names = [c.name for c in caps]
    folders = [out / (c.name if names.count(c.name) == 1 else f"{c.name}-{c.width}x{c.height}") for c in caps]
    for cap, f in zip(caps, folders, strict=True):
        if folders.count(f) > 1:
            raise HarnessError(f"{cap.path}: another capture of the same name and size would write to {f} too; "
                               "run them with separate --out folders")
        for p in [f.resolve(), *f.resolve().parents]:
            if (p / "capture.json").is_file():
                raise HarnessError(f"--out {out}: {f} is inside the capture folder {p}; outputs never go into a "
                                   "capture (choose another --out)")
    return folders


def _includes(a) -> list | None:
    """--include DIR ...: the include search path after the effect's folder (ReShade's EffectSearchPaths);
    None: the default (harness.run.default_include_dirs)."""
    if not a.include:
        return None
    dirs = [Path(d) for d in a.include]
    for d in dirs:
        if not d.is_dir():
            raise HarnessError(f"--include {d}: not a folder")
    return dirs


def cmd_compile(a) -> int:
    from .preset import read_preset
    from .run import collect_definitions, compile_effect
    w, h = _size(a.size)
    p = read_preset(a.preset) if a.preset else None
    defs = collect_definitions(w, h, None, p.definitions(Path(a.effect).name) if p else {},
                               _pairs(a.define, "-D"))
    c = compile_effect(a.effect, w, h, defs, a.technique, _includes(a))
    tech = c.effect.technique(a.technique)
    print(f"{a.effect}: technique {tech.name}, {len(tech.passes)} passes "
          f"({'from cache' if c.cached else 'compiled'} in {c.compile_ms:.0f} ms)")
    for (stage, entry), m in c.modules.items():
        print(f"  {stage:4} {entry:24} {len(m.spirv):7d} bytes")
    return 0


def cmd_bench(a) -> int:
    import json

    from . import bench
    from .capture import find_captures, load_capture
    from .io import atomic_write, write_text
    from .run import REPO
    if a.list:
        print(bench.configs.listing())
        return 0
    folders = [Path(c) for c in a.captures] or find_captures(REPO / "captures")
    caps = [load_capture(f) for f in folders]
    caps = [c for c in caps if c.references]
    if not caps:
        raise HarnessError("no capture with references to bench against")
    configs = bench.resolve(a.configs)
    if not a.configs:
        print(f"bench: default configurations: {', '.join(c.name for c in configs)}")
    names = {c.name for c in configs}
    if a.roofline and not any(f"{n}-fetchonly" in names for n in names):
        raise HarnessError(f"--roofline {a.roofline}: no configuration here has its fetch-only twin to plot against "
                           "(add one, e.g. medium and medium-fetchonly)")
    extras: dict = {}
    if a.model:
        from .isa import model
        for b in a.model:
            model.board(b)  # an unknown board fails before an hour of benching
    done = _resumed(a, caps, configs) if a.resume else None

    def save(records):  # each record as it is measured: an interrupted bench keeps them (--resume)
        if a.json:
            write_text(a.json, json.dumps(records, indent=1) + "\n")
    records = bench.run_bench(caps, configs, a.repeat, a.device, extras=extras, done=done, on_record=save)
    if a.model:
        from .bench.modelled import add_modelled
        add_modelled(records, configs, caps, a.model)
    print()
    print(bench.markdown(records, extras))
    if a.json:
        write_text(a.json, json.dumps(records, indent=1) + "\n")
    if a.markdown:
        write_text(a.markdown, bench.markdown(records, extras) + "\n")
    if a.plot:
        atomic_write(a.plot, lambda tmp: bench.pareto_plot(records, tmp))
    if a.roofline:
        atomic_write(a.roofline, lambda tmp: bench.roofline_plot(records, tmp))
    return 0


def _resumed(a, caps, configs) -> list[dict]:
    """The records of an interrupted bench in --json, checked to belong to this bench (same commit)."""
    import json

    from .run import commit
    if not a.json:
        raise HarnessError("--resume needs --json FILE: the records of the interrupted bench")
    path = Path(a.json)
    if not path.is_file():
        return []
    try:
        records = json.loads(path.read_text())
        if not isinstance(records, list) or not all(isinstance(r, dict) and "capture" in r and "config" in r
                                                     for r in records):
            raise ValueError
    except ValueError:
        raise HarnessError(f"{path}: not a bench JSON (a list of records): cannot resume from it") from None
    rev = commit()
    other = {r.get("commit") for r in records} - {rev}
    if other:
        raise HarnessError(f"{path}: records from commit {', '.join(sorted(map(str, other)))}, this is {rev}: "
                           "resuming would mix two versions (run without --resume)")
    wanted = {(c.name, k.name) for c in caps for k in configs}
    kept = [r for r in records if (r["capture"], r["config"]) in wanted]
    print(f"bench: resuming: {len(kept)} of {len(wanted)} records already in {path}", file=sys.stderr)
    return kept


def cmd_stress(a) -> int:
    from . import stress
    cases = stress.quick_cases() if a.quick else stress.full_cases()
    if a.only:
        cases = [c for c in cases if any(o in c.name for o in a.only)]
        if not cases:
            raise HarnessError(f"--only {' '.join(a.only)}: no stress case matches (--only takes parts of case "
                               "names; run without it to see them all)")
    results = stress.run_stress(cases, Path(a.out), a.device)
    failed = [r for r in results if r[1]]
    checks = stress.CHECKS["n"]
    print(f"stress: {len(results)} cases, {checks} invariant checks, {len(failed)} failed"
          + (f" (reproductions under {a.out})" if failed else ""))
    return 1 if failed else 0


def cmd_regress(a) -> int:
    from . import regress
    from .capture import find_captures, load_capture
    from .run import REPO, commit
    folders = [Path(c) for c in a.captures] or find_captures(REPO / "captures")
    caps = [load_capture(f) for f in folders]
    if a.update and not a.force:  # goldens record a commit and an effect: both must be what they say
        if not Path(a.effect).resolve().is_relative_to(REPO):
            raise HarnessError(f"regress --update: {a.effect} is outside this repository, so the goldens could not "
                               "name the effect they came from (pass --force to write them anyway)")
        if commit().endswith("-dirty"):
            raise HarnessError("regress --update: the tree has uncommitted changes, so the goldens could not name "
                               "the commit they came from (commit first, or pass --force)")
    rows = regress.regress(caps, a.effect, Path(a.goldens), a.update, Path(a.report) if a.report else None,
                           a.device)
    if a.update:
        return 0
    print(f"\n{'capture':12} {'config':8} {'texture':28} {'mean':>9} {'max':>8} {'% beyond':>9}  verdict")
    for r in rows:
        print(f"{r.capture:12} {r.config:8} {r.texture:28} {r.mean:9.5f} {r.worst:8.4f} {100 * r.fraction:9.2f}  "
              f"{'ok' if r.ok else 'REGRESSED ' + r.note}")
    bad = [r for r in rows if not r.ok]
    print(f"regress: {len(rows)} outputs compared, {len(bad)} regressed"
          + (f"; report in {a.report}/index.html" if a.report else ""))
    return 1 if bad else 0


def cmd_tune(a) -> int:
    from .bench.tune import depth_settings, tune
    from .capture import load_capture
    caps = [load_capture(Path(c)) for c in a.captures]
    tune(caps, a.budget_ms, Path(a.out), a.configs, a.repeat, a.device, settings_only=a.settings_only,
         objective=a.objective, budget_model=a.budget_model)
    print(f"tune: wrote {a.out}")
    if not a.settings_only:
        print(f"tune: the game's depth settings belong in ReShade.ini, not the preset (they apply to every depth "
              f"effect): under [GENERAL], {depth_settings(caps[0])} (`ssilvb preset depth --reshade-ini "
              f"ReShade.ini --capture {a.captures[0]} --write` puts them there)")
    return 0


def cmd_capture_render(a) -> int:
    from .capture.render import render
    from .capture.scene import SCENE_DIR
    scene = Path(a.scene) if a.scene.endswith(".json") else SCENE_DIR / f"{a.scene}.json"
    w, h = _size(a.size)
    out = render(scene, w, h, a.spp, a.out, a.overwrite, progress=lambda m: print(m, file=sys.stderr),
                 light_sampling=not a.no_light_sampling)
    print(f"capture render: wrote {out}")
    return 0


def _noise(cap) -> str:
    """The references' noise, from their per-pixel standard errors (the targets for bench-size captures:
    AO sigma <= 0.01, indirect relative noise <= 5 %)."""
    import numpy as np
    r = cap.references
    if "ao" not in r or "ao_sigma" not in r:
        return ""
    s = r["ao"] >= 0
    out = f"; AO sigma mean {r['ao_sigma'][s].mean():.4f}, max {r['ao_sigma'][s].max():.3f}"
    if "indirect" in r and "indirect_sigma" in r:
        mean = float(r["indirect"][s].mean())
        rel = float(np.sqrt((r["indirect_sigma"][s].astype(np.float64) ** 2).mean())) / max(mean, 1e-12)
        out += f"; indirect mean {mean:.4f}, relative noise {100 * rel:.1f} %"
    return out


def cmd_capture_validate(a) -> int:
    from .capture import load_capture
    from .errors import CaptureError
    bad = 0
    for folder in a.captures:
        try:
            cap = load_capture(folder)
            refs = ", ".join(cap.references) or "no references"
            print(f"{folder}: ok ({cap.width}x{cap.height}, {refs}){_noise(cap)}")
            if "near" not in cap.camera:
                print(f"{folder}: note: camera.near is not given; the effect's default near plane then sets the "
                      "scale of every radius (pass --near when importing)")
        except CaptureError as e:
            bad += 1
            print(f"{folder}: {e}", file=sys.stderr)
    return EXIT_ERROR if bad else 0


def cmd_capture_crosscheck(a) -> int:
    from .capture.crosscheck import crosscheck
    bad = 0
    for folder in a.captures:
        print(f"{folder}: Embree against the capture's references ({a.spp} directions at one pixel in "
              f"{a.stride}x{a.stride})", file=sys.stderr)
        for agreement in crosscheck(folder, a.scene, a.stride, a.spp):
            print(f"{folder}: {agreement}")
            bad += not agreement.agrees
    return 1 if bad else 0


def cmd_capture_bounce(a) -> int:
    from .capture.bounce import bounce, plot, read_records, record, recorded
    if a.recorded and a.write:
        raise HarnessError("capture bounce: --recorded reads what --write records; pass one of them")
    if a.bench and not a.plot:
        raise HarnessError("capture bounce: --bench marks configurations on the --plot")
    records = read_records(a.bench) if a.bench else None  # checked before minutes of tracing
    marked = a.configs.split(",") if a.configs else []
    missing = [c for c in marked if not any(r["config"] == c for r in records or [])]
    if missing:
        raise HarnessError(f"capture bounce: {', '.join(missing)}: not in {a.bench or 'the records (--bench)'}")
    found = []
    for folder in a.captures:
        if a.recorded:
            b = recorded(folder)
        else:
            b = bounce(folder, a.scene, a.spp, a.stride, progress=lambda m: print(m, file=sys.stderr))
        found.append(b)
        print(f"{folder}: {b}")
        if a.write:
            record(folder, b)
            print(f"{folder}: recorded under references.indirect.sources in capture.json")
    if a.plot:
        plot(found, a.plot, records, marked)
        print(f"capture bounce: wrote {a.plot}")
    return 0


def cmd_capture_import(a) -> int:
    from .capture.importers import import_capture
    notes: list = []
    out = import_capture(a.source, Path(a.out), Path(a.depth), Path(a.colour) if a.colour else None,
                         Path(a.meta) if a.meta else None, a.fov, a.depth_mode, a.reversed, a.upside_down,
                         a.far_plane, a.near, a.overwrite, a.encoding, notes)
    print(f"capture import: wrote {out}")
    for n in notes:
        print(f"capture import: warning: {n}", file=sys.stderr)
    if a.fov is None and not _has_fov(out):
        return 0  # validate would only repeat that the camera is still to be calibrated
    return cmd_capture_validate(argparse.Namespace(captures=[str(out)]))


def _has_fov(folder: Path) -> bool:
    from .capture import read_metadata
    return "fov_y_degrees" in read_metadata(folder, require_camera=False).get("camera", {})


def cmd_calibrate(a) -> int:
    import json

    from .capture.calibrate import calibrate, load_frame, write_into_capture
    from .io import write_text
    frames = [load_frame(folder) for folder in a.captures]
    if len({f.name for f in frames}) < len(frames):
        raise HarnessError("calibrate: two captures share a folder name; their results would share a key")
    known = None
    if a.known_distance:
        x, y, d = a.known_distance
        if not (d > 0 and math.isfinite(d)):
            raise HarnessError(f"--known-distance: the view depth must be a positive number, got {d:g}")
        known = (x, y, d)
    if a.eye_height is not None and not (a.eye_height > 0 and math.isfinite(a.eye_height)):
        raise HarnessError(f"--eye-height must be a positive number of metres, got {a.eye_height:g}")
    if a.fov is not None and not 1 <= a.fov <= 179:
        raise HarnessError(f"--fov must be a vertical field of view from 1 to 179 degrees, got {a.fov:g}")
    if a.near is not None and not (a.near > 0 and math.isfinite(a.near)):
        raise HarnessError(f"--near must be a positive number of metres, got {a.near:g}")
    result = calibrate(frames, a.eye_height, known, a.fov,
                       progress=lambda m: print(f"calibrate: {m}", file=sys.stderr), near=a.near)
    for name, found in result.frames.items():
        print(name)
        for key, f in found.items():
            value = "unknown" if f.value is None else f"{f.value:g}"
            iv = ""
            if f.interval and f.value is not None:
                iv = " [" + ", ".join("inf" if not math.isfinite(v) else f"{v:.4g}" for v in f.interval) + "]"
            print(f"  {key:52s} {value + iv:26s} {f.confidence:4.2f}  {f.evidence}")
    if a.json:
        write_text(a.json, json.dumps(result.json(), indent=2) + "\n")
        print(f"calibrate: wrote {a.json}", file=sys.stderr)
    if a.plot:
        from .capture.calibrate import plot
        plot(result, a.plot)
        print(f"calibrate: wrote {a.plot}", file=sys.stderr)
    if a.write_capture:
        for folder, frame in zip(a.captures, frames, strict=True):
            changes = write_into_capture(folder, result.frames[frame.name])
            print(f"calibrate: {folder}/capture.json: " + ("; ".join(changes) if changes else "unchanged"),
                  file=sys.stderr)
    return 0


def cmd_preset_create(a) -> int:
    from .games import FILES, create
    out = create(Path(a.out), a.captures, a.budget_ms, a.eye_height, tuple(a.known_distance) if a.known_distance
                 else None, a.fov, a.budget_model, a.repeat, a.device, a.overwrite,
                 progress=lambda m: print(m, file=sys.stderr), near=a.near)
    print(f"preset create: wrote {', '.join(str(out / f) for f in FILES)}")
    return 0


def cmd_preset_merge(a) -> int:
    from .preset import merge_fragment, read_preset
    fragment = read_preset(a.fragment)
    user = read_preset(a.preset)
    if not fragment.sections.get("SSILVB.fx"):
        raise HarnessError(f"{fragment.path}: no [SSILVB.fx] section: not an SSILVB preset fragment")
    report = merge_fragment(user, fragment, "SSILVB.fx", a.position)
    target = user.write(a.out or a.preset)
    for change in report.changes or ["nothing to change: the preset already holds the fragment's settings"]:
        print(f"preset merge: {change}")
    print(f"preset merge: wrote {target}")
    if report.depth:
        from .preset import join_definitions
        print(f"preset merge: {a.fragment} holds depth settings, which belong in ReShade.ini (they apply to every "
              f"depth effect) and were not written: {join_definitions(report.depth)} (`ssilvb preset depth "
              f"--reshade-ini ReShade.ini --from {a.fragment} --write`)", file=sys.stderr)
    return 0


def cmd_preset_depth(a) -> int:
    from .preset import (
        DEPTH_PREFIX,
        depth_advice,
        global_definitions,
        new_preset,
        read_preset,
        set_global_definitions,
        split_definitions,
    )
    if a.capture:
        from .capture import load_capture
        needed = load_capture(a.capture).definitions()
        what = a.capture
    else:
        src = read_preset(a.source)
        needed = global_definitions(src)
        for table in (src.root, *src.sections.values()):
            if "PreprocessorDefinitions" in table:
                needed.update(split_definitions(table["PreprocessorDefinitions"][0], src.path))
        needed = {k: v for k, v in needed.items() if k.startswith(DEPTH_PREFIX)}
        what = a.source
        if not needed:
            raise HarnessError(f"{a.source}: holds no RESHADE_DEPTH_* definition")
    ini_path = Path(a.reshade_ini)
    if ini_path.exists() and not ini_path.is_file():
        raise HarnessError(f"{ini_path}: not a file")
    ini = read_preset(ini_path) if ini_path.is_file() else new_preset(ini_path)
    preset = read_preset(a.preset) if a.preset else None
    rows = depth_advice(needed, ini, preset)
    for name, want, got, where, verdict in rows:
        print(f"{name:40s} needs {want:12s} gets {got:12s} from {where}: {verdict}")
    bad = [r for r in rows if r[4] != "ok"]
    if a.write:
        set_global_definitions(ini, needed)
        ini.write()
        print(f"preset depth: wrote {', '.join(f'{k}={v}' for k, v in needed.items())} into [GENERAL] of {ini_path}")
        left = [r for r in depth_advice(needed, ini, preset) if r[4] != "ok"]
        for name, *_ , verdict in left:
            print(f"preset depth: {name}: {verdict}", file=sys.stderr)
        return 1 if left else 0
    if bad:
        print(f"preset depth: {len(bad)} of {len(rows)} depth settings for {what} are not as the game needs "
              "(--write sets them in ReShade.ini)", file=sys.stderr)
    return 1 if bad else 0


def cmd_isa(a) -> int:
    import json

    from . import isa
    from .bench import configs as bench_configs
    from .bench.modelled import config_jobs, modelled_ms
    from .io import write_text
    from .isa import model
    from .preset import read_preset
    from .run import collect_definitions
    w, h = _size(a.size)
    families = list(isa.FAMILIES) if a.family == ["all"] else (a.family or isa.DEFAULT_FAMILIES)
    boards = [model.board(n) for n in a.model or []]
    if boards and not a.configs:
        raise HarnessError("--model needs --configs (the model counts a configuration's slices and steps)")
    families = list(dict.fromkeys([*families, *(b.family for b in boards)]))
    if a.configs and (a.define or a.preset):
        # each configuration brings its own definitions; applying these too would name figures by the wrong name
        raise HarnessError("-D and --preset apply to --effect only; with --configs, each configuration's own "
                           "definitions are compiled (`ssilvb bench --list` lists them)")
    configs = bench_configs.resolve(a.configs) if a.configs else []
    if configs:
        jobs = config_jobs(configs, w, h)
    else:
        p = read_preset(a.preset) if a.preset else None
        defs = collect_definitions(w, h, None, p.definitions(Path(a.effect).name) if p else {},
                                   _pairs(a.define, "-D"))
        jobs = [isa.job(Path(a.effect).stem, a.effect, defs, w, h, a.technique)]
    ratios = []
    for r in a.ratio or []:
        num, _, den = r.partition("/")
        if not num or not den or {num, den} - {j["name"] for j in jobs}:
            raise HarnessError(f"--ratio {r!r}: expected A/B, two of the configurations given with --configs")
        ratios.append((num, den))
    results = []
    for family in families:
        print(f"isa: {family} ({isa.FAMILIES.get(family, '?')}): compiling {len(jobs)} configuration(s)",
              file=sys.stderr)
        res = isa.measure(jobs, family, Path(a.asm) if a.asm else None)
        results.append(res)
        print(f"\n== {family}: " + isa.table(res, a.pass_name))
        for b in (b for b in boards if b.family == family):
            for c in configs:
                m = modelled_ms(res["configs"][c.name], c, None, {}, b)
                print(f"modelled on {b.name} at {w}x{h}, every pixel marching every step: {c.name} "
                      f"{m['ms']:.3f} ms, slice pass {m['slices_ms']:.4g} ms ({m['bound']} bound)")
        for num, den in ratios:
            passes = [a.pass_name] if a.pass_name else [
                p["name"] for p in res["configs"][num] if isa.sample_loop(p)
                and any(q["name"] == p["name"] and isa.sample_loop(q) for q in res["configs"][den])]
            for name in passes:
                q = isa.ratio(res, num, den, name)
                print(f"{num} / {den}, pass {name}: sample-loop VALU {q['valu'][0]} / {q['valu'][1]} = "
                      f"{q['valu_ratio']:.2f}, transcendental {q['trans'][0]} / {q['trans'][1]}, "
                      f"VGPRs {q['vgprs'][0]} / {q['vgprs'][1]}, waves per SIMD {q['waves'][0]} / {q['waves'][1]}")
    if a.json:
        write_text(a.json, json.dumps(results, indent=1) + "\n")
    return 0


def cmd_info(a) -> int:
    from .fx.preprocess import glslang_path
    from .gpu import list_devices, validation_available
    for d in list_devices():
        print(f"device: {d['name']} ({d['type']}), Vulkan {d['api_version']}, driver {d['driver_version']}")
    v = subprocess.run([glslang_path(), "--version"], capture_output=True, text=True).stdout.splitlines()
    print(f"glslang: {v[0].split(':', 1)[-1].strip() if v else 'unknown'}")
    print(f"validation layer: {'available' if validation_available() else 'not installed'}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .run import DEFAULT_EFFECT
    effect = str(DEFAULT_EFFECT)
    ap = argparse.ArgumentParser(prog="ssilvb", description="Run the SSILVB ReShade effect offline on Vulkan.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    _add_run(sub, effect)
    _add_compile(sub, effect)
    _add_bench(sub)
    _add_tune(sub)
    _add_capture(sub)
    _add_calibrate(sub)
    _add_preset(sub)
    _add_stress(sub)
    _add_regress(sub, effect)
    _add_isa(sub, effect)
    _add_info(sub)
    return ap


def _add_run(sub, default_effect: str) -> None:
    r = sub.add_parser("run", help="run the effect over captures and write its outputs")
    r.add_argument("captures", nargs="*", help="capture folders (default: every capture under captures/)")
    r.add_argument("--effect", default=default_effect)
    r.add_argument("--include", action="append", metavar="DIR",
                   help="include search folder after the effect's own (ReShade's EffectSearchPaths), repeatable")
    r.add_argument("--preset", help="ReShadePreset.ini to apply")
    r.add_argument("--reshade-ini", metavar="FILE", help="a ReShade.ini: its [GENERAL] PreprocessorDefinitions "
                                                        "apply as the global ones (over the capture's)")
    r.add_argument("-D", dest="define", action="append", metavar="NAME=VALUE", help="preprocessor definition")
    r.add_argument("--set", action="append", metavar="UNIFORM=VALUE", help="uniform value")
    r.add_argument("--out", default="out", help="output folder (one subfolder per capture)")
    r.add_argument("--device", default="auto", choices=["auto", "cpu", "gpu"])
    r.add_argument("--repeat", type=_positive, default=3, help="timed runs after one warm-up (default 3)")
    r.add_argument("--technique", metavar="NAME", help="the technique to run (default: the first declared); "
                                                       "'all': every one in declaration order, as ReShade's list")
    r.add_argument("--frames", type=_positive, metavar="N",
                   help="run N consecutive frames, all timed, instead of a warm-up and --repeat: framecount and "
                        "timer advance and render targets keep what the last frame left (effects that accumulate)")
    r.add_argument("--frame-ms", type=float, default=1000.0 / 60.0, metavar="MS",
                   help="the frame time the frametime and timer sources advance by (default 16.67, 60 Hz)")
    r.add_argument("--validation", action="store_true", help="enable the Khronos validation layer")
    r.set_defaults(func=cmd_run)


def _add_compile(sub, default_effect: str) -> None:
    c = sub.add_parser("compile", help="compile every pass and print its modules")
    c.add_argument("--effect", default=default_effect)
    c.add_argument("--include", action="append", metavar="DIR", help="include search folder, repeatable")
    c.add_argument("--preset")
    c.add_argument("-D", dest="define", action="append", metavar="NAME=VALUE")
    c.add_argument("--size", default="1920x1080", help="BUFFER_WIDTH x BUFFER_HEIGHT (default 1920x1080)")
    c.add_argument("--technique")
    c.set_defaults(func=cmd_compile)


def _add_bench(sub) -> None:
    b = sub.add_parser("bench", help="run time against error for configurations over captures with references")
    b.add_argument("captures", nargs="*",
                   help="capture folders (default: every capture under captures/ with references)")
    b.add_argument("--configs", nargs="+", action="extend", metavar="NAME",
                   help="configuration names, ReShadePreset.ini files, or any effect: FILE.fx[@Technique]"
                        "[?Uniform=Value,...][#ao=[1-]Texture.channel][#indirect=Texture.rgb]")
    b.add_argument("--repeat", type=_positive, default=5, help="timed runs per configuration after one warm-up")
    b.add_argument("--json", help="write the records as JSON (as each is measured)")
    b.add_argument("--resume", action="store_true",
                   help="keep the records already in --json (an interrupted bench of this commit) and run the rest")
    b.add_argument("--markdown", help="write the tables as Markdown")
    b.add_argument("--plot", help="write the Pareto plot (PNG)")
    b.add_argument("--roofline", help="write the slice pass against its fetch-only twin (PNG)")
    b.add_argument("--device", default="auto", choices=["auto", "cpu", "gpu"])
    b.add_argument("--list", action="store_true", help="list the configurations and what each measures, and exit")
    b.add_argument("--model", nargs="+", action="extend", metavar="BOARD",
                   help="add modelled GPU milliseconds at 1080p on these boards (ssilvb isa's counts through the "
                        "throughput model; boards: rx6800xt, rx6900xt, steamdeck, rx7900xtx, vega64, rx580)")
    b.set_defaults(func=cmd_bench)


def _add_tune(sub) -> None:
    t = sub.add_parser("tune", help="write the most accurate preset that fits a time budget on these captures")
    t.add_argument("captures", nargs="+", help="capture folders of one game")
    t.add_argument("--budget-ms", type=float, required=True, help="total GPU milliseconds per frame allowed")
    t.add_argument("--out", required=True, help="the ReShadePreset.ini to write")
    t.add_argument("--configs", nargs="+", action="extend", metavar="NAME",
                   help="candidates (default: the quality presets, full and half resolution)")
    t.add_argument("--repeat", type=_positive, default=3)
    t.add_argument("--objective", choices=["final", "ao"], default="final",
                   help="what to minimise: the final frame's HDR-FLIP against the reference frame (default), or "
                        "the AO buffer's error")
    t.add_argument("--budget-model", metavar="BOARD",
                   help="measure the budget in modelled GPU milliseconds at 1080p on this board (e.g. rx6800xt, "
                        "steamdeck) instead of this machine's time")
    t.add_argument("--settings-only", action="store_true",
                   help="write only the chosen settings (a quality preset), not the captures' depth and camera")
    t.add_argument("--device", default="auto", choices=["auto", "cpu", "gpu"])
    t.set_defaults(func=cmd_tune)


def _add_capture(sub) -> None:
    from .capture.importers import IMPORTERS
    cap = sub.add_parser("capture", help="render, validate captures").add_subparsers(dest="capture_cmd", required=True)
    cr = cap.add_parser("render", help="render a capture with Mitsuba 3 references from captures/scenes/SCENE.json")
    cr.add_argument("scene", help="a scene name (captures/scenes/NAME.json) or a path to a scene .json")
    cr.add_argument("--size", default="320x180")
    cr.add_argument("--spp", type=int, default=256,
                    help="directions per pixel for the references (the square of an even number: 64, 256, 1024)")
    cr.add_argument("--out", help="capture folder to write (default: captures/SCENE)")
    cr.add_argument("--overwrite", action="store_true", help="replace an existing capture")
    cr.add_argument("--no-light-sampling", action="store_true",
                    help="find emitters by cosine-distributed rays alone (to measure what light sampling saves)")
    cr.set_defaults(func=cmd_capture_render)
    cc = cap.add_parser("crosscheck", help="recompute a rendered capture's AO and indirect references with Embree "
                                           "and test that they agree within their noise")
    cc.add_argument("captures", nargs="+", help="capture folders rendered from captures/scenes/<folder name>.json")
    cc.add_argument("--scene", help="the scene description (default: captures/scenes/<folder name>.json)")
    cc.add_argument("--stride", type=int, default=2, help="check every STRIDE-th pixel in each direction")
    cc.add_argument("--spp", type=int, default=256, help="directions per pixel (the square of an even number)")
    cc.set_defaults(func=cmd_capture_crosscheck)
    cb = cap.add_parser("bounce", help="split a rendered capture's one bounce of light by where it comes from: "
                                       "surfaces the frame shows (all a screen-space method can gather), "
                                       "hidden ones, off screen")
    cb.add_argument("captures", nargs="+", help="capture folders rendered from captures/scenes/<folder name>.json")
    cb.add_argument("--scene", help="the scene description (default: captures/scenes/<folder name>.json)")
    cb.add_argument("--stride", type=int, default=2, help="every STRIDE-th pixel in each direction")
    cb.add_argument("--spp", type=int, default=64, help="directions per pixel (the square of an even number)")
    cb.add_argument("--write", action="store_true",
                    help="record the shares in capture.json (the bench then reports the indirect bias against "
                         "the visible share)")
    cb.add_argument("--recorded", action="store_true", help="use the shares capture.json records (no tracing)")
    cb.add_argument("--plot", metavar="FILE.png", help="a bar per capture, split by source")
    cb.add_argument("--bench", metavar="RECORDS.json",
                    help="`ssilvb bench --json` records: mark what each of --configs gathers on the plot")
    cb.add_argument("--configs", help="comma-separated configurations of --bench to mark")
    cb.set_defaults(func=cmd_capture_bounce)
    ci = cap.add_parser("import", help="make a capture from a ReShade add-on's saved frame")
    sources = "; ".join(f"{name}: {importer.help}" for name, importer in IMPORTERS.items())
    ci.add_argument("source", choices=list(IMPORTERS), help=f"the add-on that saved the files: {sources}")
    ci.add_argument("--depth", required=True, help="the depth file (EXR, TIFF or .npy)")
    ci.add_argument("--colour", help="the colour file (BMP, PNG, ...)")
    ci.add_argument("--meta", help="reshade-cv's meta.json")
    ci.add_argument("--fov", type=float, help="vertical field of view in degrees (without it and without meta.json's, "
                                              "`ssilvb calibrate --write-capture` infers it)")
    ci.add_argument("--encoding", choices=["srgb", "linear"], default="srgb",
                    help="the colour as the back buffer held it: srgb (SDR), linear (HDR scRGB)")
    ci.add_argument("--near", type=float, help="near plane distance (world units)")
    ci.add_argument("--depth-mode", choices=["linearised", "raw"], default="linearised",
                    help="frame-capture only: whether the add-on saved ReShade-linearised or raw depth")
    ci.add_argument("--reversed", action="store_true", help="raw depth is reversed")
    ci.add_argument("--upside-down", action="store_true", help="raw depth is upside down")
    ci.add_argument("--far-plane", type=float, default=1000.0, help="RESHADE_DEPTH_LINEARIZATION_FAR_PLANE")
    ci.add_argument("--out", required=True, help="capture folder to write")
    ci.add_argument("--overwrite", action="store_true")
    ci.set_defaults(func=cmd_capture_import)
    cv = cap.add_parser("validate", help="check captures and report every problem with the file it is in")
    cv.add_argument("captures", nargs="+")
    cv.set_defaults(func=cmd_capture_validate)


def _add_stress(sub) -> None:
    st = sub.add_parser("stress", help="adversarial inputs and settings through the effect, checking invariants")
    st.add_argument("--quick", action="store_true", help="the small set make test runs")
    st.add_argument("--only", nargs="+", metavar="TEXT", help="only cases whose name contains one of these")
    st.add_argument("--out", default="out/stress", help="where failing cases are written")
    st.add_argument("--device", default="auto", choices=["auto", "cpu", "gpu"])
    st.set_defaults(func=cmd_stress)


def _add_regress(sub, default_effect: str) -> None:
    g = sub.add_parser("regress", help="compare every pass's output with the stored goldens")
    g.add_argument("captures", nargs="*", help="capture folders (default: every capture under captures/)")
    g.add_argument("--effect", default=default_effect)
    g.add_argument("--goldens", default=str(Path(default_effect).parent.parent / "tests" / "goldens"))
    g.add_argument("--update", action="store_true", help="write the goldens (the only way they change)")
    g.add_argument("--force", action="store_true",
                   help="with --update: write goldens from an effect outside this repository or a tree with "
                        "uncommitted changes")
    g.add_argument("--report", help="write an HTML report with images into this folder")
    g.add_argument("--device", default="auto", choices=["auto", "cpu", "gpu"])
    g.set_defaults(func=cmd_regress)


def _add_isa(sub, default_effect: str) -> None:
    from .isa import FAMILIES
    i = sub.add_parser("isa", help="what a real GPU compiler (AMD's, through RADV's null device) makes of each "
                                   "pass: registers, occupancy, instruction counts per loop; no GPU needed")
    i.add_argument("--effect", default=default_effect)
    i.add_argument("--preset")
    i.add_argument("-D", dest="define", action="append", metavar="NAME=VALUE")
    i.add_argument("--technique")
    i.add_argument("--configs", nargs="+", action="extend", metavar="NAME",
                   help="bench configurations (or presets) to compile instead of --effect / -D / --preset")
    i.add_argument("--family", action="append", metavar="CHIP",
                   help=f"GPU family, repeatable: {', '.join(FAMILIES)}, or all (default navi21)")
    i.add_argument("--pass", dest="pass_name", metavar="NAME", help="only this pass")
    i.add_argument("--ratio", action="append", metavar="A/B",
                   help="compare two --configs: sample-loop VALU, registers and waves per pass")
    i.add_argument("--model", nargs="+", action="extend", metavar="BOARD",
                   help="modelled milliseconds of each --configs configuration on these boards (harness.isa.model)")
    i.add_argument("--size", default="1920x1080", help="BUFFER_WIDTH x BUFFER_HEIGHT (default 1920x1080)")
    i.add_argument("--json", help="write the figures as JSON")
    i.add_argument("--asm", metavar="DIR", help="write each pass's assembly to DIR/<family>/<config>/<pass>.s")
    i.set_defaults(func=cmd_isa)


def _add_calibrate(sub) -> None:
    c = sub.add_parser("calibrate", help="infer a game's depth settings, FOV, far and near plane from its frames")
    c.add_argument("captures", nargs="+", help="capture folders of one game (camera and depth settings may be "
                                               "missing from their capture.json)")
    c.add_argument("--eye-height", type=float, metavar="METRES",
                   help="the camera's height above the floor: gives the near plane (needs the FOV)")
    c.add_argument("--known-distance", type=float, nargs=3, metavar=("X", "Y", "METRES"),
                   help="the view depth at pixel (X, Y) of the first capture: gives the near plane")
    c.add_argument("--fov", type=float, metavar="DEGREES", help="the vertical FOV, when known (not inferred)")
    c.add_argument("--near", type=float, metavar="METRES",
                   help="the near plane, when known (an engine's default: Unreal 0.1, Unity 0.3); with --eye-height "
                        "it gives the FOV from the floor where the angles cannot")
    c.add_argument("--json", metavar="FILE", help="write every value under its capture.json key, with its "
                                                 "confidence, interval and evidence")
    c.add_argument("--write-capture", action="store_true",
                   help="fill the known values into each capture.json (unknown ones are left as they are)")
    c.add_argument("--plot", metavar="FILE.png", help="draw the evidence: the planes and spheres found, depth against "
                                                      "colour edges, the angle error against the FOV")
    c.set_defaults(func=cmd_calibrate)


def _add_preset(sub) -> None:
    from .isa.model import BOARDS
    p = sub.add_parser("preset", help="per-game presets: create one from frames, merge one into yours, check "
                                      "ReShade.ini's depth settings").add_subparsers(dest="preset_cmd", required=True)
    c = p.add_parser("create", help="a game's preset from its frames: calibrate, then tune within a budget")
    c.add_argument("out", help="the folder to write (SSILVB.ini, depth-settings.ini, calibration.json, README.md)")
    c.add_argument("captures", nargs="+", help="capture folders of the game (their settings may be missing)")
    c.add_argument("--budget-ms", type=float, required=True, help="total milliseconds per frame allowed")
    c.add_argument("--budget-model", choices=sorted(BOARDS), help="the budget is modelled GPU time on this board")
    c.add_argument("--eye-height", type=float, metavar="METRES", help="camera height over the floor (near plane)")
    c.add_argument("--known-distance", type=float, nargs=3, metavar=("X", "Y", "METRES"),
                   help="view depth at a pixel of the first capture (near plane)")
    c.add_argument("--fov", type=float, metavar="DEGREES", help="the vertical FOV, when known")
    c.add_argument("--near", type=float, metavar="METRES", help="the near plane, when known")
    c.add_argument("--repeat", type=_positive, default=3)
    c.add_argument("--device", default="auto", choices=["auto", "cpu", "gpu"])
    c.add_argument("--overwrite", action="store_true", help="replace an existing folder")
    c.set_defaults(func=cmd_preset_create)
    m = p.add_parser("merge", help="merge SSILVB's section of a fragment into your preset, keeping every other line")
    m.add_argument("fragment", help="an SSILVB preset (presets/quality/*.ini, a game's SSILVB.ini)")
    m.add_argument("preset", help="your ReShadePreset.ini (other effects, hotkeys and comments are kept)")
    m.add_argument("--out", help="write here instead of over PRESET")
    m.add_argument("--position", choices=["first", "last"], default="first",
                   help="where SSILVB goes in Techniques (default first: before grading and sharpening)")
    m.set_defaults(func=cmd_preset_merge)
    d = p.add_parser("depth", help="compare the depth settings a game needs with ReShade.ini's (and a preset's)")
    d.add_argument("--reshade-ini", required=True, metavar="FILE", help="the game's ReShade.ini")
    src = d.add_mutually_exclusive_group(required=True)
    src.add_argument("--capture", help="a capture of the game (its capture.json's reshade_depth)")
    src.add_argument("--from", dest="source", metavar="FILE",
                     help="an ini holding the settings (a game folder's depth-settings.ini)")
    d.add_argument("--preset", help="the preset you play with: a depth setting in it overrides ReShade.ini's")
    d.add_argument("--write", action="store_true", help="set them in ReShade.ini's [GENERAL] PreprocessorDefinitions")
    d.set_defaults(func=cmd_preset_depth)


def _add_info(sub) -> None:
    i = sub.add_parser("info", help="Vulkan devices, driver and API versions, glslang version")
    i.set_defaults(func=cmd_info)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except HarnessError as e:
        print(f"ssilvb: error: {e}", file=sys.stderr)
        return EXIT_ERROR
    except KeyboardInterrupt:
        print("ssilvb: interrupted (outputs already written are complete; none is half-written)", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
