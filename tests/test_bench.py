"""The bench: its records have exactly the documented keys, errors come from the references, the skips are
counted, and the reports are written. (No timing is asserted: times are figures, not tests.)"""
from __future__ import annotations

import json

import numpy as np
import pytest

from harness import bench
from harness.capture import load_capture, synth
from harness.cli import main
from harness.errors import HarnessError
from harness.run import REPO


def test_records_tables_and_plots(tmp_path):
    caps = [synth.capture("pole", 64, 36, strata=4), synth.capture("demo-room", 64, 36, strata=4)]
    configs = bench.resolve(["medium", "gtao-medium", "ao-medium", "ao-medium-fetchonly", "medium-noskip-sky"])
    lines = []
    records = bench.run_bench(caps, configs, repeat=2, device="auto", progress=lines.append)
    assert len(records) == 10 and len(lines) == 10
    for r in records:
        assert tuple(r) == bench.RECORD_KEYS
        assert tuple(r["error"]) == bench.ERROR_KEYS
        assert r["total_ms_min"] <= r["total_ms"] <= r["total_ms_max"]
        assert "Slices" in r["passes"]
    by = {(r["capture"], r["config"]): r for r in records}
    # AO error against the ray-cast reference: real numbers for images, none for the fetch-only twin.
    assert 0 < by[("pole", "medium")]["error"]["ao_mae"] < 0.1
    assert by[("pole", "ao-medium-fetchonly")]["error"]["ao_mae"] is None
    assert by[("pole", "medium")]["error"]["gi_rel_rmse"] is None  # no indirect reference in these captures
    # The demo room has sky: the sky skip skips its share of pixels, and is off when disabled.
    sky = by[("demo-room", "medium")]["skipped"]["sky_pixels"]
    assert sky > 0.05
    assert by[("demo-room", "medium-noskip-sky")]["skipped"]["sky_pixels"] == 0.0
    md = bench.markdown(records)
    assert "| gtao-medium |" in md and "### demo-room" in md
    # The summary leads: means over the captures, as the README quotes them.
    assert md.startswith("### Means over 2 captures")
    mean_low = (by[("pole", "medium")]["error"]["ao_mae"] + by[("demo-room", "medium")]["error"]["ao_mae"]) / 2
    assert f"| medium | {mean_low:.4f} |" in md.split("### pole")[0]
    bench.pareto_plot(records, tmp_path / "p.png")
    bench.roofline_plot(records, tmp_path / "r.png")
    for f in ("p.png", "r.png"):
        assert (tmp_path / f).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_quality_presets_come_from_the_fx():
    assert bench.configs.quality_presets() == {"low": 0, "medium": 1, "high": 2, "ultra": 3}


def test_unknown_config_is_an_error():
    with pytest.raises(HarnessError, match="unknown bench configuration 'turbo'"):
        bench.resolve(["turbo"])


def test_cli_writes_json(tmp_path, capsys):
    out = tmp_path / "b.json"
    assert main(["bench", str(REPO / "captures" / "pole"), "--configs", "low", "--repeat", "1",
                 "--json", str(out)]) == 0
    recs = json.loads(out.read_text())
    assert recs[0]["config"] == "low" and np.isfinite(recs[0]["total_ms"])
    assert recs[0]["error"]["gi_rel_rmse"] is not None  # the capture carries Mitsuba references
    # The accurate composite's estimates against the references (the effect's declared debug views).
    assert 0 <= recs[0]["error"]["ambient_share_mae"] < 1 and 0 < recs[0]["error"]["albedo_mae"] < 1
    out = capsys.readouterr().out
    row = [c.strip() for c in next(line for line in out.splitlines() if line.startswith("| low |")).split("|")]
    # the medians of the indirect bias (unbounded, against what the frame shows, within radius), the estimates
    medians = row[5].split(", ")
    assert medians[0] != "-" and medians[2] != "-" and row[9] != "-" and row[10] != "-"


def test_the_frame_is_split_into_light_removed_and_bounce_added():
    """frame_removed and frame_added come from the effect's frame without its bounce (the declared view
    "without_bounce"): the untouched frame removes and adds nothing, and twice the bounce's strength adds twice
    the light and removes the same."""
    cap = load_capture(REPO / "captures" / "box-corner")
    configs = bench.resolve(["off", "low", "shaders/SSILVB.fx?SSILVB_Quality=0,SSILVB_IndirectStrength=2.0"])
    recs = bench.run_bench([cap], configs, repeat=1, progress=lambda s: None)
    off, low, twice = (r["error"] for r in recs)
    assert abs(off["frame_removed"]) < 1e-3 and off["frame_added"] == 0.0
    # In this closed corner the truth takes away three quarters of the frame's ambient light (the walls reach
    # beyond any radius) and adds a bounce; the effect finds part of each.
    assert 0.05 < low["frame_removed"] < 1.0 and 0.1 < low["frame_added"] < 1.0
    assert twice["frame_removed"] == pytest.approx(low["frame_removed"], rel=1e-4)
    assert twice["frame_added"] == pytest.approx(2 * low["frame_added"], rel=0.01)


def test_the_configuration_list_is_documented():
    """Every configuration says what it measures, `bench --list` prints them, and README.md's list is the one
    `python -m harness.bench.configs` generates."""
    from harness.bench import configs
    assert all(c.doc for c in configs.builtin().values())
    assert configs.listing(markdown=True) in (REPO / "README.md").read_text()
    assert main(["bench", "--list"]) == 0


def test_tune_writes_a_preset_that_loads(tmp_path):
    from harness.bench.tune import tune
    from harness.preset import read_preset
    caps = [synth.capture("pole", 48, 27, strata=4)]
    out = tmp_path / "Game.ini"
    lines = []
    chosen, summary = tune(caps, 1e6, out, ["low", "high-half"], repeat=1, progress=lines.append, objective="ao")
    best = min(summary, key=lambda s: s["error"])
    assert chosen.name == best["config"].name and any("chose" in line for line in lines)
    pr = read_preset(out)
    assert pr.root["Techniques"][0] == "SSILVB@SSILVB.fx"
    defs = pr.definitions("SSILVB.fx")
    # the capture's depth settings are ReShade.ini's, not the preset's (they would override it for every effect)
    assert not any(k.startswith("RESHADE_DEPTH_") for k in defs)
    assert pr.uniforms("SSILVB.fx")["SSILVB_FovY"][0] == "60.000000"
    with pytest.raises(HarnessError, match="no configuration fits 0.001 ms"):
        tune(caps, 0.001, tmp_path / "x.ini", ["low"], repeat=1, progress=lambda s: None)
    assert not (tmp_path / "x.ini").exists()
    # By default tune minimises the final frame's error; an analytic capture has no reference frame, so it takes
    # the costliest configuration, and a rendered one the lowest FLIP.
    chosen, summary = tune(caps, 1e6, tmp_path / "y.ini", ["low", "high-half"], repeat=1, progress=lines.append)
    assert all(s["error"] is None for s in summary)
    assert chosen.name == max(summary, key=lambda s: s["ms"])["config"].name
    real = [load_capture(REPO / "captures" / "groove")]
    chosen, summary = tune(real, 1e6, tmp_path / "z.ini", ["low", "medium-classic"], repeat=1, progress=lines.append)
    assert chosen.name == min(summary, key=lambda s: s["error"])["config"].name


def test_the_report_reproduces_readme_tables_from_records(tmp_path, capsys):
    """`python -m harness.bench.report` on records: FLIP / off summed over captures, the worst capture, the
    count below off, groups apart, the quality check with its tie, and slice-pass ratios."""
    from harness.bench import report

    def rec(cap, cfg, flip, slices=10.0, ao=0.03):
        err = {"ao_mae": ao, "gi_bias": -0.5, "final_flip": flip}
        return {"capture": cap, "config": cfg, "passes": {"Slices": slices}, "error": err}
    flips = {"a": {"off": 0.2, "low": 0.19, "medium": 0.1, "high": 0.09, "ultra": 0.0915},
             "b": {"off": 0.1, "low": 0.2, "medium": 0.12, "high": 0.11, "ultra": 0.105},
             "h": {"off": 0.1, "low": 0.09, "medium": 0.08, "high": 0.07, "ultra": 0.1}}
    records = [rec(c, k, v, slices=20.0 if k == "medium" else 10.0) for c, d in flips.items() for k, v in d.items()]
    records += [rec(c, k, 0.1) for c in flips for k in ("ao-medium", "gtao-medium")]
    next(r for r in records if (r["capture"], r["config"]) == ("b", "ultra"))["error"]["ao_mae"] = 0.05
    path = tmp_path / "b.json"
    path.write_text(json.dumps(records))
    assert report.main([str(path), "--group", "held=h"]) == 0
    out = capsys.readouterr().out
    assert "| `medium` | 0.0300 | -0.50 | 0.1100 | 0.733 (1.200), 1/2 | 0.800 (0.800), 1/1 | 20 |" in out
    # h: 0.07 at High, 0.1 at Ultra
    assert "| `h` (held out), **FLIP rises with quality** |" in out and out.count("FLIP rises with quality") == 1
    assert out.count("AO rises with quality") == 1 and "| `b`, **AO rises with quality** | 0.1000 | 0.2000" in out
    assert report.main([str(path), "--ratio", "medium/low"]) == 0
    assert "medium / low, slice pass: 2.00–2.00× over 3 captures" in capsys.readouterr().out
    assert report.main([str(tmp_path / "missing.json")]) == 2
    # The frame's split as a plot: refused, with nothing written, for records that lack the keys or the configuration
    out = tmp_path / "split.png"
    assert report.main([str(path), "--frame-plot", str(out)]) == 2 and not out.exists()
    assert "no capture has frame_removed" in capsys.readouterr().err
    for r in records:
        r["error"].update(frame_removed=0.3, frame_added=0.5)
    path.write_text(json.dumps(records))
    assert report.main([str(path), "--frame-plot", str(out), "--configs", "medium,turbo"]) == 2 and not out.exists()
    assert "turbo" in capsys.readouterr().err
    assert report.main([str(path), "--frame-plot", str(out), "--configs", "medium,ao-medium"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_gpu_bench_refuses_without_a_gpu(tmp_path, capsys):
    from harness.bench import gpu
    from harness.gpu import list_devices
    if any(d["type"] != "CPU" for d in list_devices()):
        pytest.skip("a GPU is present: make gpu-bench would run, not refuse")
    assert gpu.main(["--out", str(tmp_path)]) == 2
    assert "no GPU" in capsys.readouterr().err and not list(tmp_path.iterdir())


def test_an_interrupted_bench_keeps_its_records_and_resumes(tmp_path, capsys, monkeypatch):
    import json

    import harness.bench as bench
    from harness.cli import main
    out = tmp_path / "b.json"
    args = ["bench", str(REPO / "captures" / "open-sky"), "--configs", "low", "low-half", "--repeat", "1",
            "--json", str(out)]
    real, calls = bench.run_effect, []

    def interrupt_second(cap, effect, preset, defines, uniforms, *a, **k):
        calls.append(uniforms)
        if len(calls) > 5:  # the first record (its run, the skip counters, the two estimate views, the frame
            # without its bounce), then stop
            raise KeyboardInterrupt
        return real(cap, effect, preset, defines, uniforms, *a, **k)
    monkeypatch.setattr(bench, "run_effect", interrupt_second)
    assert main(args) == 130
    first = json.loads(out.read_text())
    assert [r["config"] for r in first] == ["low"]
    monkeypatch.setattr(bench, "run_effect", real)
    assert main([*args, "--resume"]) == 0
    assert "resuming: 1 of 2" in capsys.readouterr().err
    done = json.loads(out.read_text())
    assert [r["config"] for r in done] == ["low", "low-half"] and done[0] == first[0]
    stale = [{**done[0], "commit": "0000000"}]
    out.write_text(json.dumps(stale))
    assert main([*args, "--resume"]) == 2
    assert "resuming would mix two versions" in capsys.readouterr().err


def test_any_effect_is_a_configuration_with_a_mapping_of_its_outputs(tmp_path, capsys):
    """FILE.fx@Technique?Uniform=Value#ao=[1-]Texture.channel: a foreign effect's AO, read where the mapping says
    (at half size: resampled), gives the AO error of its constant visibility against the reference."""
    import numpy as np

    from harness.bench import run_bench
    from harness.bench.configs import resolve
    from harness.capture import load_capture
    probe = REPO / "tests" / "data" / "probes" / "flat_ao.fx"
    cap = load_capture(REPO / "captures" / "demo-room")
    cfgs = resolve([f"{probe}@FlatAOApply?Level=0.6#ao=Vis.r", f"{probe}#ao=1-Vis.g"])
    assert [c.name for c in cfgs] == ["flat_ao@FlatAOApply?Level=0.6", "flat_ao"]
    assert cfgs[0].technique == "FlatAOApply" and cfgs[1].technique == "FlatAO"
    records = run_bench([cap], cfgs, repeat=1, progress=lambda s: None, skips=False)
    ref = cap.references["ao"]
    have = ref >= 0
    for rec, level in zip(records, (0.6, 0.8), strict=True):
        assert abs(rec["error"]["ao_mae"] - np.abs(level - ref[have]).mean()) < 2e-3, rec["config"]
    assert list(records[0]["passes"]) == ["pass0", "pass1"]
    for bad, message in ((f"{probe}#ao=Nope.r", "declares no texture 'Nope'"),
                         (f"{probe}#ao=Vis.q", "expected #result=Texture.channels"),
                         (f"{probe}?Nope=1", "declares no uniform 'Nope'"),
                         (f"{probe}@Missing", "no technique named 'Missing'"),
                         (str(tmp_path / "none.fx"), "is not an .fx file")):
        with pytest.raises(HarnessError, match=message):
            resolve([bad])
