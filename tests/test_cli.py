"""The command line: run writes what it promises, compile reports file:line, bad input exits non-zero."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from harness.capture import load_capture
from harness.cli import main
from harness.io import read_image

REPO = Path(__file__).resolve().parent.parent


def test_run_writes_outputs(tmp_path, capsys):
    rc = main(["run", str(REPO / "captures" / "demo-room"), "--out", str(tmp_path), "--repeat", "2",
               "--set", "SSILVB_DebugView=2", "--validation"])
    out = capsys.readouterr()
    assert rc == 0, out.err
    assert "validation:" not in out.err
    d = tmp_path / "demo-room"
    for f in ("final.exr", "final.png", "SSILVB_ViewDepthTex.exr", "SSILVB_NormalsTex.exr", "run.json"):
        assert (d / f).is_file(), f
    info = json.loads((d / "run.json").read_text())
    assert [p["name"] for p in info["passes"]][:2] == ["ViewDepth", "Normals"]
    assert info["timed_runs"] == 2 and info["device"]["name"]
    assert info["uniforms"]["SSILVB_DebugView"] == [2]
    cap = load_capture(REPO / "captures" / "demo-room")
    assert info["uniforms"]["SSILVB_FovY"] == [cap.camera["fov_y_degrees"]]  # bound by `capture = "..."`
    assert info["definitions"]["RESHADE_DEPTH_INPUT_IS_REVERSED"] == "1"
    assert "[1/1] demo-room" in out.out


def test_compile_prints_modules_and_reports_errors(tmp_path, capsys):
    assert main(["compile", "--size", "64x32"]) == 0
    assert "PS_Normals" in capsys.readouterr().out
    bad = tmp_path / "bad.fx"
    bad.write_text("float4 PS(float4 p : SV_Position) : SV_Target\n{\n    return nope;\n}\n"
                   "technique T { pass { VertexShader = PS; PixelShader = PS; } }\n")
    assert main(["compile", "--effect", str(bad)]) == 2
    assert "bad.fx:3:" in capsys.readouterr().err


@pytest.mark.parametrize("size", ["abc", "0x5", "64x", "9000x10", "64x36x2"])
def test_bad_sizes_are_refused_with_a_message(size, tmp_path, capsys):
    assert main(["compile", "--size", size]) == 2
    assert main(["capture", "render", "fence", "--size", size, "--out", str(tmp_path / "x")]) == 2
    assert "expected WIDTHxHEIGHT" in capsys.readouterr().err and not (tmp_path / "x").exists()


def test_bad_capture_exits_nonzero_and_writes_nothing(tmp_path, capsys):
    (tmp_path / "broken").mkdir()
    (tmp_path / "broken" / "capture.json").write_text("[]")
    assert main(["run", str(tmp_path / "broken"), "--out", str(tmp_path / "out")]) == 2
    assert "capture.json" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_info(capsys):
    assert main(["info"]) == 0
    out = capsys.readouterr().out
    assert "device:" in out and "glslang:" in out


def test_preset_applies(tmp_path, capsys):
    p = tmp_path / "p.ini"
    p.write_text("Techniques=SSILVB@SSILVB.fx\nPreprocessorDefinitions=SSILVB_DEPTH_MIPS=4\n\n"
                 "[SSILVB.fx]\nSSILVB_DebugView=1\n")
    assert main(["run", str(REPO / "captures" / "demo-room"), "--out", str(tmp_path), "--preset", str(p),
                 "--repeat", "1"]) == 0
    info = json.loads((tmp_path / "demo-room" / "run.json").read_text())
    assert info["uniforms"]["SSILVB_DebugView"] == [1]
    assert info["definitions"]["SSILVB_DEPTH_MIPS"] == "4"
    final = read_image(tmp_path / "demo-room" / "final.exr").pixels
    assert np.allclose(final[..., 0], final[..., 1])  # the depth view is grey
    p.write_text("[SSILVB.fx]\nSSILVB_FovY=400\n")
    assert main(["run", str(REPO / "captures" / "demo-room"), "--out", str(tmp_path / "x"), "--preset",
                 str(p)]) == 2
    err = capsys.readouterr().err
    assert "p.ini:2: SSILVB_FovY = 400 is outside its range [5, 170]" in err


def test_linear_captures_declare_an_hdr_back_buffer():
    from harness.run import collect_definitions
    cap = load_capture(REPO / "captures" / "emissive-patch")
    assert cap.colour_encoding == "linear"
    defs = collect_definitions(cap.width, cap.height, cap, {}, {})
    assert defs["BUFFER_COLOR_SPACE"] == "2" and defs["BUFFER_COLOR_BIT_DEPTH"] == "16"
    srgb = load_capture(REPO / "captures" / "pole")
    assert collect_definitions(srgb.width, srgb.height, srgb, {}, {})["BUFFER_COLOR_SPACE"] == "1"


def test_capture_render_without_light_sampling(tmp_path):
    out = tmp_path / "ep"
    assert main(["capture", "render", "emissive-patch", "--size", "16x9", "--spp", "4", "--out", str(out),
                 "--no-light-sampling"]) == 0
    assert load_capture(out).reference_info["indirect"]["rays"] == 4


def test_a_roofline_without_a_fetch_only_twin_is_refused_before_anything_runs(tmp_path, capsys):
    out = tmp_path / "roofline.png"
    out.write_bytes(b"keep")
    assert main(["bench", str(REPO / "captures" / "groove"), "--configs", "low", "--roofline", str(out)]) == 2
    assert "no configuration here has its fetch-only twin" in capsys.readouterr().err
    assert out.read_bytes() == b"keep"


def test_run_keeps_same_named_captures_apart_and_never_writes_into_a_capture(tmp_path, capsys):
    small, big = REPO / "captures" / "groove", REPO / "captures" / "bench" / "groove"
    from harness.capture import load_capture
    from harness.cli import _output_folders
    folders = _output_folders([load_capture(small), load_capture(big)], tmp_path)
    assert folders == [tmp_path / "groove-320x180", tmp_path / "groove-960x540"]
    before = {p: p.stat().st_mtime_ns for p in (REPO / "captures" / "groove").iterdir()}
    assert main(["run", str(small), "--out", str(REPO / "captures"), "--repeat", "1"]) == 2
    assert "outputs never go into a capture" in capsys.readouterr().err
    assert {p: p.stat().st_mtime_ns for p in (REPO / "captures" / "groove").iterdir()} == before
    # A bad capture after a good one: nothing is written for either.
    (tmp_path / "bad").mkdir()
    (tmp_path / "bad" / "capture.json").write_text("{")
    assert main(["run", str(small), str(tmp_path / "bad"), "--out", str(tmp_path / "o"), "--repeat", "1"]) == 2
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("args, message", [
    (["--set", "SSILVB_Radius"], "expected NAME=VALUE"),
    (["--set", "SSILVB_Radius=1_0"], "cannot be '1_0'"),
    (["-D", "BUFFER_WIDTH=64"], "BUFFER_WIDTH is defined by ReShade itself"),
])
def test_values_python_would_misread_are_refused(tmp_path, capsys, args, message):
    assert main(["run", str(REPO / "captures" / "groove"), "--out", str(tmp_path / "o"), *args]) == 2
    assert message in capsys.readouterr().err and not (tmp_path / "o").exists()


@pytest.mark.parametrize("verb", [["run", "--out", "o"], ["bench"], ["tune", "--budget-ms", "9", "--out", "t.ini"]])
def test_repeat_must_be_at_least_one(verb, capsys):
    with pytest.raises(SystemExit) as e:
        main([verb[0], str(REPO / "captures" / "groove"), *verb[1:], "--repeat", "0"])
    assert e.value.code == 2 and "at least 1" in capsys.readouterr().err


def test_a_rerun_replaces_the_output_folder_whole_and_an_interrupted_one_leaves_it(tmp_path, capsys, monkeypatch):
    cap = str(REPO / "captures" / "open-sky")
    assert main(["run", cap, "--out", str(tmp_path), "--repeat", "1", "-D", "SSILVB_DEBUG=1"]) == 0
    d = tmp_path / "open-sky"
    assert (d / "SSILVB_SlicesDebugTex.exr").is_file()
    assert main(["run", cap, "--out", str(tmp_path), "--repeat", "1"]) == 0
    assert not (d / "SSILVB_SlicesDebugTex.exr").exists()  # no stale output of the run with other definitions
    before = {p.name: p.read_bytes() for p in d.iterdir()}
    import harness.run as run

    calls = []

    def interrupted(path, data, *a, **k):
        calls.append(path)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(path, data, *a, **k)
    real = run.write_image
    monkeypatch.setattr(run, "write_image", interrupted)
    assert main(["run", cap, "--out", str(tmp_path), "--repeat", "1", "--set", "SSILVB_DebugView=3"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert {p.name: p.read_bytes() for p in d.iterdir()} == before  # the previous outputs, as they were
    assert [p.name for p in tmp_path.iterdir()] == ["open-sky"]  # no partial folder left behind


def test_a_copy_of_the_effect_without_its_headers_does_not_compile_against_the_repositorys(tmp_path, capsys):
    import shutil
    shutil.copy(REPO / "shaders" / "SSILVB.fx", tmp_path / "SSILVB.fx")
    assert main(["compile", "--effect", str(tmp_path / "SSILVB.fx"), "--size", "64x32"]) == 2
    assert f"{tmp_path / 'SSILVB.fx'}:" in capsys.readouterr().err  # names the file and line of the #include
    assert main(["compile", "--effect", str(tmp_path / "SSILVB.fx"), "--size", "64x32",
                 "--include", str(REPO / "shaders")]) == 0  # given the headers' folder, as ReShade's search path
    shutil.copytree(REPO / "shaders" / "SSILVB", tmp_path / "SSILVB")
    assert main(["compile", "--effect", str(tmp_path / "SSILVB.fx"), "--size", "64x32"]) == 0
    assert main(["compile", "--include", str(tmp_path / "nope")]) == 2


def test_precedence_is_printed_and_recorded(tmp_path, capsys):
    """Definitions: ReShade < capture (global) < preset < -D, as ReShade applies a preset over ReShade.ini;
    uniforms: default < preset < capture (what it measured) < --set. Conflicts are warned about."""
    preset = tmp_path / "OpenGL-game.ini"  # a preset that (wrongly) carries depth settings
    preset.write_text("PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_REVERSED=0,RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=1\n"
                      "Techniques=SSILVB@SSILVB.fx\n\n[SSILVB.fx]\nSSILVB_FovY=70.000000\nSSILVB_NearPlane=0.050000\n"
                      "SSILVB_Quality=2\n")
    rc = main(["run", str(REPO / "captures" / "demo-room"), "--out", str(tmp_path), "--repeat", "1",
               "--preset", str(preset), "--set", "SSILVB_NearPlane=0.2"])
    err = capsys.readouterr().err
    assert rc == 0
    assert "sets RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=1 over the capture's 0" in err
    assert "sets SSILVB_FovY=70.000000, the capture's fov_y_degrees says 60.0: the capture's wins" in err
    assert "SSILVB_NearPlane=0.050000" not in err  # --set decided it: nothing to warn about
    info = json.loads((tmp_path / "demo-room" / "run.json").read_text())
    d, u = info["sources"]["definitions"], info["sources"]["uniforms"]
    assert d["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"].endswith("OpenGL-game.ini") and d["BUFFER_WIDTH"] == "ReShade"
    assert info["definitions"]["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"] == "1"
    assert u["SSILVB_FovY"] == "capture (fov_y_degrees)" and u["SSILVB_NearPlane"] == "--set"
    assert u["SSILVB_Quality"] == f"{preset}:7" and \
        u["SSILVB_Albedo"] == "the effect's default"
    assert info["uniforms"]["SSILVB_NearPlane"] == [0.2] and len(info["warnings"]) >= 2
    assert main(["run", str(REPO / "captures" / "demo-room"), "--out", str(tmp_path), "--repeat", "1"]) == 0
    assert "warning" not in capsys.readouterr().err


def test_input_reshade_itself_writes_is_read(tmp_path, capsys):
    """A preset with a byte order mark, CRLF and LF mixed, // comments and a uniform's hotkey; an effect with a
    byte order mark and a #pragma message."""
    preset = tmp_path / "Game.ini"
    preset.write_bytes(b"\xef\xbb\xbfTechniques=SSILVB@SSILVB.fx\r\n// saved by ReShade\nPreprocessorDefinitions="
                       b"SSILVB_DEBUG=0\r\n\r\n[SSILVB.fx]\nKeySSILVB_DebugView=0,0,0,0\r\nSSILVB_Quality=2\n")
    assert main(["run", str(REPO / "captures" / "open-sky"), "--preset", str(preset), "--out", str(tmp_path / "o"),
                 "--repeat", "1"]) == 0
    info = json.loads((tmp_path / "o" / "open-sky" / "run.json").read_text())
    assert info["uniforms"]["SSILVB_Quality"] == [2] and info["definitions"]["SSILVB_DEBUG"] == "0"
    fx = tmp_path / "bom.fx"
    generic = (REPO / "tests" / "data" / "generic.fx").read_bytes()
    fx.write_bytes(b"\xef\xbb\xbf#pragma message \"building\"\n" + generic)
    assert main(["compile", "--effect", str(fx), "--size", "64x32"]) == 0


def test_more_bad_input_is_one_clear_line(tmp_path, capsys, monkeypatch):
    import time
    me = tmp_path / "self.fx"
    me.write_text('#include "self.fx"\n')
    t0 = time.perf_counter()
    assert main(["compile", "--effect", str(me)]) == 2
    assert "#include cycle without an include guard: self.fx -> self.fx" in capsys.readouterr().err
    assert time.perf_counter() - t0 < 10  # at once, not after the preprocessor's timeout
    assert main(["stress", "--only", "NOSUCH"]) == 2
    assert "no stress case matches" in capsys.readouterr().err
    assert main(["capture", "render", "pole", "--spp", "0", "--out", str(tmp_path / "x")]) == 2
    assert "--spp must be the square of an even number" in capsys.readouterr().err
    (tmp_path / "exists").mkdir()
    t0 = time.perf_counter()
    assert main(["capture", "render", "pole", "--size", "32x18", "--spp", "4", "--out", str(tmp_path / "exists")]) == 2
    assert "already exists (pass --overwrite" in capsys.readouterr().err and time.perf_counter() - t0 < 5
    # --validation: the layer's messages make the run fail, not only print
    import harness.run as run
    real = run.run_effect

    def noisy(*a, **k):
        res = real(*a, **k)
        res.validation.append("VUID-test: a message")
        return res
    monkeypatch.setattr(run, "run_effect", noisy)
    assert main(["run", str(REPO / "captures" / "open-sky"), "--out", str(tmp_path / "v"), "--repeat", "1",
                 "--validation"]) == 1
    assert "validation layer reported 1 message" in capsys.readouterr().err


def test_bad_capture_metadata_and_out_paths_are_one_line(tmp_path, capsys):
    import shutil
    for name, edit, message in (
            ("float-flag", lambda d: d["reshade_depth"].update(RESHADE_DEPTH_INPUT_IS_REVERSED=1.0),
             "reshade_depth.RESHADE_DEPTH_INPUT_IS_REVERSED must be an integer (0 or 1), got 1.0"),
            ("deep", None, "nested too deeply to be capture metadata"),
            ("digits", lambda d: d["camera"].update(fov_y_degrees=int("6" + "0" * 400)),
             "camera.fov_y_degrees must be a number in [1, 179]")):
        cap = tmp_path / name
        shutil.copytree(REPO / "captures" / "open-sky", cap)
        if edit is None:
            (cap / "capture.json").write_text("[" * 100000 + "]" * 100000)
        else:
            meta = json.loads((cap / "capture.json").read_text())
            edit(meta)
            (cap / "capture.json").write_text(json.dumps(meta))
        assert main(["capture", "validate", str(cap)]) == 2
        assert message in capsys.readouterr().err
    (tmp_path / "afile").write_text("")
    assert main(["run", str(REPO / "captures" / "open-sky"), "--out", str(tmp_path / "afile")]) == 2
    assert "a file is there, not a folder" in capsys.readouterr().err
    assert main(["run", str(REPO / "captures" / "open-sky"), "--out", str(tmp_path / "afile" / "sub")]) == 2
    assert "--out" in capsys.readouterr().err


def test_a_damaged_spirv_cache_entry_is_rebuilt(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    fx = str(REPO / "tests" / "data" / "generic.fx")
    assert main(["compile", "--effect", fx, "--size", "64x32"]) == 0
    for spv in (tmp_path / "ssilvb" / "spirv").glob("*.spv"):
        spv.write_bytes(spv.read_bytes()[: len(spv.read_bytes()) // 2])  # truncated
    from harness import run
    run._COMPILED.clear()
    out = tmp_path / "o"
    assert main(["run", str(REPO / "captures" / "open-sky"), "--effect", fx, "--out", str(out), "--repeat", "1"]) == 0
    assert (out / "open-sky" / "final.exr").is_file()


def test_an_effect_among_many_others_stages_only_what_it_includes(tmp_path, capsys):
    """A real ReShade Shaders/ folder holds many effects: only the files the effect includes are read."""
    import shutil
    shutil.copy(REPO / "shaders" / "SSILVB.fx", tmp_path / "SSILVB.fx")
    shutil.copytree(REPO / "shaders" / "SSILVB", tmp_path / "SSILVB")
    (tmp_path / "Huge.fx").write_text("// another effect\n" + "float x;\n" * (1 << 20))  # 9 MiB
    assert main(["compile", "--effect", str(tmp_path / "SSILVB.fx"), "--size", "64x32"]) == 0
    assert main(["compile", "--effect", str(tmp_path / "Huge.fx"), "--size", "64x32"]) == 2
    assert "MiB of sources" in capsys.readouterr().err


def test_repeated_list_options_add_up():
    """`--configs` and `--model` given twice take both lists: `ssilvb isa ... --model rx6800xt --model steamdeck`
    modelled only the Steam Deck, the second list replacing the first."""
    from harness.cli import build_parser
    args = build_parser().parse_args(["isa", "--configs", "ao-medium", "--configs", "gtao-medium", "medium",
                                      "--model", "rx6800xt", "--model", "steamdeck"])
    assert args.configs == ["ao-medium", "gtao-medium", "medium"] and args.model == ["rx6800xt", "steamdeck"]
    args = build_parser().parse_args(["bench", "captures/pole", "--configs", "low", "--configs", "high",
                                      "--model", "vega64", "--model", "rx580"])
    assert args.configs == ["low", "high"] and args.model == ["vega64", "rx580"]
