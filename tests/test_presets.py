"""ReShadePreset.ini files: reading, precedence of definitions, and every file under presets/."""
from __future__ import annotations

from pathlib import Path

import pytest

from harness import fx
from harness.errors import PresetError
from harness.preset import read_preset
from harness.run import DEFAULT_EFFECT, parse_uniform_value

REPO = Path(__file__).resolve().parent.parent


def test_reader(tmp_path):
    p = tmp_path / "p.ini"
    p.write_text("\ufeffTechniques=SSILVB@SSILVB.fx,Other@Other.fx\nPreprocessorDefinitions=A=1,B=2,C\n\n"
                 "[SSILVB.fx]\nPreprocessorDefinitions=B=3\nSSILVB_FovY=75.500000\n\n[Other.fx]\nX=1\n")
    pr = read_preset(p)
    assert pr.root["Techniques"][0] == "SSILVB@SSILVB.fx,Other@Other.fx"
    assert pr.definitions("SSILVB.fx") == {"A": "1", "B": "3", "C": "1"}  # per-effect wins over root
    assert pr.uniforms("SSILVB.fx") == {"SSILVB_FovY": ("75.500000", f"{p}:6")}


def test_malformed_preset_names_file_and_line(tmp_path):
    p = tmp_path / "bad.ini"
    p.write_text("Techniques=SSILVB@SSILVB.fx\n[SSILVB.fx\n")
    with pytest.raises(PresetError, match=r"bad\.ini:2: malformed section header"):
        read_preset(p)
    p.write_text("[SSILVB.fx]\njust words\n")
    with pytest.raises(PresetError, match=r"bad\.ini:2: expected key=value"):
        read_preset(p)


SHIPPED = sorted(p for p in (REPO / "presets").rglob("*.ini") if p.name != "depth-settings.ini")


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: str(p.relative_to(REPO / "presets")))
def test_shipped_presets_name_only_what_the_effect_declares(path):
    pr = read_preset(path)
    eff = fx.load_effect(DEFAULT_EFFECT, {**fx.reshade_macros(320, 180), **pr.definitions("SSILVB.fx")})
    values = pr.uniforms("SSILVB.fx")
    assert values, f"{path.name} sets no SSILVB uniform"
    for name, (text, where) in values.items():
        assert name in eff.uniforms, f"{where}: {name} is not declared by SSILVB.fx"
        parse_uniform_value(eff.uniforms[name], text, where)  # raises when out of the annotated range


def test_shipped_presets_hold_no_depth_settings():
    """Depth settings are ReShade.ini's: a preset's would override the user's for every effect."""
    for path in SHIPPED:
        assert not any(k.startswith("RESHADE_DEPTH_") for k in read_preset(path).definitions("SSILVB.fx")), path


@pytest.mark.parametrize("game", sorted(p.parent for p in (REPO / "presets" / "games").glob("*/SSILVB.ini")),
                         ids=lambda p: p.name)
def test_a_game_folder_agrees_with_the_frames_it_was_made_from(game):
    """The worked example was made from bundled captures whose settings are known: what calibrate wrote must
    be them (FOV within 1 degree, near within 5 %, the flags exact, the far plane decoding depth within 1 %)."""
    import json

    from harness.capture import load_capture
    from harness.preset import global_definitions
    made_by = (game / "README.md").read_text().split("ssilvb preset create ", 1)[1].split("\n", 1)[0].split()
    frames = [REPO / a for a in made_by[1:] if a.startswith("captures/")]
    assert frames, "the README names the frames the folder was made from"
    depth = global_definitions(read_preset(game / "depth-settings.ini"))
    assert all(k.startswith("RESHADE_DEPTH_") for k in depth)
    u = read_preset(game / "SSILVB.ini").uniforms("SSILVB.fx")
    for folder in frames:
        cap = load_capture(folder)
        assert abs(float(u["SSILVB_FovY"][0]) - cap.camera["fov_y_degrees"]) <= 1
        assert abs(float(u["SSILVB_NearPlane"][0]) / cap.camera["near"] - 1) <= 0.05
        for k, v in cap.reshade_depth.items():
            if k.endswith("FAR_PLANE"):
                assert float(depth[k]) >= v / 1.01 if v >= 1e6 else abs(float(depth[k]) / v - 1) < 0.01
            else:
                assert depth[k] == str(v), k
    assert set(json.loads((game / "calibration.json").read_text())) == {f.name for f in frames}


REAL_LIKE = [
    # The shape ReShade itself writes (root keys sorted, six-decimal floats, one section per effect).
    "KeyOverlay=0,0,0,0\nPreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_REVERSED=0\n"
    "Techniques=SSILVB@SSILVB.fx,SMAA@SMAA.fx\nTechniqueSorting=SMAA@SMAA.fx,SSILVB@SSILVB.fx\n\n"
    "[SMAA.fx]\nEdgeDetectionThreshold=0.100000\n\n[SSILVB.fx]\nSSILVB_FovY=70.000000\nSSILVB_SkyColor=0.550000,0.650000,0.800000\n",
    # Windows line endings, a byte-order mark, a comment, no final newline (hand-edited files).
    "\ufeffTechniques=SSILVB@SSILVB.fx\r\n; tuned for a game\r\n\r\n[SSILVB.fx]\r\nSSILVB_Quality=2",
]


@pytest.mark.parametrize("text", REAL_LIKE, ids=["reshade-written", "hand-edited"])
def test_round_trip_is_byte_exact(tmp_path, text):
    p = tmp_path / "game.ini"
    p.write_bytes(text.encode("utf-8"))
    pr = read_preset(p)
    assert pr.text() == text
    pr.write(tmp_path / "copy.ini")
    assert (tmp_path / "copy.ini").read_bytes() == text.encode("utf-8")


def test_set_formats_as_reshade_does(tmp_path):
    p = tmp_path / "g.ini"
    p.write_text(REAL_LIKE[0])
    pr = read_preset(p)
    pr.set("SSILVB.fx", "SSILVB_FovY", 55.5)
    pr.set("SSILVB.fx", "SSILVB_Quality", 3)
    pr.set("NewEffect.fx", "Flag", True)
    pr.set(None, "PreprocessorDefinitions", "RESHADE_DEPTH_INPUT_IS_REVERSED=1")
    pr.write()
    again = read_preset(p)
    assert again.uniforms("SSILVB.fx")["SSILVB_FovY"][0] == "55.500000"
    assert again.uniforms("SSILVB.fx")["SSILVB_Quality"][0] == "3"
    assert again.uniforms("NewEffect.fx")["Flag"][0] == "1"
    assert again.definitions("SSILVB.fx") == {"RESHADE_DEPTH_INPUT_IS_REVERSED": "1"}
    assert again.text().index("[SMAA.fx]") < again.text().index("[SSILVB.fx]") < again.text().index("[NewEffect.fx]")


def test_tune_merges_into_a_users_preset(tmp_path):
    """Onto an existing preset, tune's write keeps the other effects' techniques, sections and definitions."""
    from harness.bench.configs import resolve
    from harness.bench.tune import write_preset
    from harness.capture import load_capture
    path = tmp_path / "MyGame.ini"
    path.write_text("PreprocessorDefinitions=MXAO_ENABLE_IL=1\nTechniques=MXAO@qUINT_mxao.fx\n"
                    "TechniqueSorting=MXAO@qUINT_mxao.fx\n\n[qUINT_mxao.fx]\nMXAO_SAMPLE_RADIUS=2.5\n")
    write_preset(resolve(["medium-half"])[0], load_capture(REPO / "captures" / "groove"), path)
    p = read_preset(path)
    assert p.root["Techniques"][0] == "MXAO@qUINT_mxao.fx,SSILVB@SSILVB.fx"
    assert p.sections["qUINT_mxao.fx"]["MXAO_SAMPLE_RADIUS"][0] == "2.5"
    defs = p.definitions("SSILVB.fx")
    assert defs["MXAO_ENABLE_IL"] == "1" and defs["SSILVB_HALF_RES"] == "1"
    assert "SSILVB_FovY" in p.sections["SSILVB.fx"]
    write_preset(resolve(["medium-half"])[0], None, path)  # again: nothing doubles
    assert read_preset(path).root["Techniques"][0] == "MXAO@qUINT_mxao.fx,SSILVB@SSILVB.fx"


# -------------------------------------------------------------------------------------------------------------
# Merging into a user's preset, and where depth settings belong

# A user's preset as ReShade writes it on Windows, edited by hand: a byte-order mark, CRLF, a hotkey for a
# technique, a uniform's hotkey, a comment, an effect that has its own definitions and the depth setting
# that (wrongly) overrides ReShade.ini's.
USER_PRESET = ("\ufeffKeyLumaSharpen@LumaSharpen.fx=46,0,0,0\r\n"
               "PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_REVERSED=0,MXAO_ENABLE_IL=1\r\n"
               "TechniqueSorting=SMAA@SMAA.fx,MXAO@qUINT_mxao.fx,LumaSharpen@LumaSharpen.fx\r\n"
               "Techniques=SMAA@SMAA.fx,MXAO@qUINT_mxao.fx,LumaSharpen@LumaSharpen.fx\r\n"
               "// tuned for the night levels\r\n\r\n"
               "[LumaSharpen.fx]\r\npattern=1\r\nsharp_strength=0.650000\r\n\r\n"
               "[SMAA.fx]\r\nKeyEdgeDetection=45,1,0,0\r\nEdgeDetectionThreshold=0.100000\r\n\r\n"
               "[qUINT_mxao.fx]\r\nPreprocessorDefinitions=MXAO_TWO_LAYER=1\r\nMXAO_SAMPLE_RADIUS=2.500000\r\n")


def _merge(tmp_path, fragment_text: str, user_text: str = USER_PRESET, position: str = "first"):
    from harness.preset import merge_fragment
    frag, user = tmp_path / "fragment.ini", tmp_path / "user.ini"
    frag.write_bytes(fragment_text.encode("utf-8"))
    user.write_bytes(user_text.encode("utf-8"))
    p = read_preset(user)
    report = merge_fragment(p, read_preset(frag), "SSILVB.fx", position)
    p.write()
    return user.read_bytes().decode("utf-8"), report


def test_merge_keeps_every_other_byte_of_the_users_preset(tmp_path):
    fragment = (REPO / "presets" / "quality" / "high-half.ini").read_text()
    merged, report = _merge(tmp_path, fragment)
    assert merged.startswith("\ufeff") and "\n" not in merged.replace("\r\n", "")  # BOM and CRLF kept
    old, new = USER_PRESET[1:].split("\r\n"), merged[1:].split("\r\n")
    changed = {"PreprocessorDefinitions", "TechniqueSorting", "Techniques"}
    # Every line of the user's preset is still there, in order, untouched except the root lists SSILVB joins.
    it = iter(new)
    for line in old:
        key = line.partition("=")[0]
        got = next(it)
        while got != line and not (key in changed and got.startswith(key + "=")):
            got = next(it)
        if key not in changed or line.startswith("PreprocessorDefinitions=MXAO_TWO_LAYER"):
            assert got == line
    p = read_preset(tmp_path / "user.ini")
    assert p.root["Techniques"][0] == "SSILVB@SSILVB.fx,SMAA@SMAA.fx,MXAO@qUINT_mxao.fx,LumaSharpen@LumaSharpen.fx"
    assert p.root["TechniqueSorting"][0].startswith("SSILVB@SSILVB.fx,SMAA@SMAA.fx")
    assert p.root["PreprocessorDefinitions"][0] == ("RESHADE_DEPTH_INPUT_IS_REVERSED=0,MXAO_ENABLE_IL=1,"
                                                    "SSILVB_HALF_RES=1")
    assert p.uniforms("SSILVB.fx")["SSILVB_Quality"][0] == "2"
    assert p.sections["qUINT_mxao.fx"]["PreprocessorDefinitions"][0] == "MXAO_TWO_LAYER=1"
    assert not report.depth
    # Merging again changes nothing.
    again, report = _merge(tmp_path, fragment, merged)
    assert again == merged and not report.changes
    # At the end of the list instead.
    last, _ = _merge(tmp_path, fragment, position="last")
    assert read_preset(tmp_path / "user.ini").root["Techniques"][0].endswith(",SSILVB@SSILVB.fx")
    assert last != merged


def test_merge_leaves_depth_settings_to_reshade_ini(tmp_path):
    fragment = ("PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_REVERSED=1,SSILVB_HALF_RES=1\n"
                "Techniques=SSILVB@SSILVB.fx\n\n[SSILVB.fx]\nSSILVB_FovY=65.000000\n")
    merged, report = _merge(tmp_path, fragment)
    assert report.depth == {"RESHADE_DEPTH_INPUT_IS_REVERSED": "1"}
    assert "RESHADE_DEPTH_INPUT_IS_REVERSED=1" not in merged  # the user's own (wrong) 0 is not touched either
    assert "SSILVB_FovY=65.000000" in merged


def test_reshade_precedence_effect_section_over_preset_root_over_reshade_ini(tmp_path):
    """ReShade looks a definition up in the preset's effect section, then its root, then ReShade.ini's
    [GENERAL] PreprocessorDefinitions (crosire/reshade, runtime::get_preprocessor_definition)."""
    from harness.preset import depth_advice, effective_definitions
    ini = tmp_path / "ReShade.ini"
    ini.write_text("[GENERAL]\nEffectSearchPaths=.\\reshade-shaders\\Shaders\\**\n"
                   "PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_REVERSED=0,RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=1,"
                   "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE=500.0\n\n[INPUT]\nKeyOverlay=36,0,0,0\n")
    preset = tmp_path / "p.ini"
    preset.write_text("PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=0,"
                      "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE=600.0\n\n[SSILVB.fx]\n"
                      "PreprocessorDefinitions=RESHADE_DEPTH_LINEARIZATION_FAR_PLANE=700.0\n")
    src = {}
    d = effective_definitions("SSILVB.fx", read_preset(ini), read_preset(preset), src)
    assert d["RESHADE_DEPTH_INPUT_IS_REVERSED"] == "0" and src["RESHADE_DEPTH_INPUT_IS_REVERSED"] == f"{ini}:3"
    assert d["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"] == "0" and src["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"] == f"{preset}:1"
    assert d["RESHADE_DEPTH_LINEARIZATION_FAR_PLANE"] == "700.0"
    assert effective_definitions("Other.fx", read_preset(ini), read_preset(preset))[
        "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE"] == "600.0"  # another effect does not see SSILVB's section
    rows = {r[0]: r for r in depth_advice({"RESHADE_DEPTH_INPUT_IS_REVERSED": "1",
                                           "RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN": "0",
                                           "RESHADE_DEPTH_INPUT_IS_LOGARITHMIC": "0"},
                                          read_preset(ini), read_preset(preset))}
    assert rows["RESHADE_DEPTH_INPUT_IS_REVERSED"][4] == "wrong: set RESHADE_DEPTH_INPUT_IS_REVERSED=1 in ReShade.ini"
    assert rows["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"][4].startswith("move to ReShade.ini")
    assert rows["RESHADE_DEPTH_INPUT_IS_LOGARITHMIC"][4].startswith("missing")


def test_the_run_compiles_with_reshade_precedence(tmp_path, gpu):
    """The same three layers through a real run: what the effect was compiled with, and that the global
    upside-down flag from ReShade.ini reaches the shader (the output changes)."""
    from harness.capture import load_capture
    from harness.run import run_effect
    cap = load_capture(REPO / "captures" / "demo-room")
    ini = tmp_path / "ReShade.ini"
    ini.write_text("[GENERAL]\nPreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=1,"
                   "RESHADE_DEPTH_INPUT_IS_MIRRORED=1,RESHADE_DEPTH_LINEARIZATION_FAR_PLANE=500.0\n")
    preset = tmp_path / "p.ini"
    preset.write_text("PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_MIRRORED=0,"
                      "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE=600.0\n\n[SSILVB.fx]\n"
                      "PreprocessorDefinitions=RESHADE_DEPTH_LINEARIZATION_FAR_PLANE=1000.0\n")
    res = run_effect(cap, preset=preset, reshade_ini=ini, device=gpu, repeat=1, warmup=0)
    d, s = res.definitions, res.sources["definitions"]
    assert (d["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"], s["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"]) == ("1", str(ini))
    assert (d["RESHADE_DEPTH_INPUT_IS_MIRRORED"], s["RESHADE_DEPTH_INPUT_IS_MIRRORED"]) == ("0", str(preset))
    assert d["RESHADE_DEPTH_LINEARIZATION_FAR_PLANE"] == "1000.0"
    assert any("sets RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=1 over the capture's 0" in w for w in res.warnings)
    plain = run_effect(cap, device=gpu, repeat=1, warmup=0)
    import numpy as np
    assert np.abs(res.outputs["final"] - plain.outputs["final"]).max() > 0.05


def _stripped_capture(tmp_path, name):
    import json
    import shutil
    dst = tmp_path / "frames" / name
    shutil.copytree(REPO / "captures" / name, dst)
    meta = json.loads((dst / "capture.json").read_text())
    del meta["camera"], meta["reshade_depth"]
    (dst / "capture.json").write_text(json.dumps(meta))
    return dst


def test_per_game_workflow_from_frames_to_the_users_files(tmp_path, capsys):
    """preset create (calibrate + tune) -> preset depth --write (ReShade.ini) -> preset merge (the user's preset):
    the README's workflow on a frame whose settings were stripped."""
    from harness.cli import main
    frame = _stripped_capture(tmp_path, "demo-room")
    game = tmp_path / "MyGame"
    assert main(["preset", "create", str(game), str(frame), "--eye-height", "1.5", "--budget-ms", "100000",
                 "--repeat", "1"]) == 0
    assert sorted(p.name for p in game.iterdir()) == ["README.md", "SSILVB.ini", "calibration.json",
                                                       "depth-settings.ini"]
    ssilvb = read_preset(game / "SSILVB.ini")
    u = ssilvb.uniforms("SSILVB.fx")
    assert abs(float(u["SSILVB_FovY"][0]) - 60) <= 1 and abs(float(u["SSILVB_NearPlane"][0]) / 0.1 - 1) <= 0.05
    assert u["SSILVB_FovInput"][0] == "0"
    assert not any(k.startswith("RESHADE_DEPTH_") for k in ssilvb.definitions("SSILVB.fx"))
    assert "RESHADE_DEPTH_INPUT_IS_REVERSED=1" in (game / "depth-settings.ini").read_text()
    capsys.readouterr()
    # The user's ReShade.ini says standard depth: depth reports it, --write fixes it, keeping the rest.
    ini = tmp_path / "ReShade.ini"
    ini.write_bytes(b"[GENERAL]\r\nEffectSearchPaths=.\\reshade-shaders\\Shaders\\**\r\n"
                    b"PreprocessorDefinitions=RESHADE_DEPTH_INPUT_IS_REVERSED=0,OTHER_SETTING=3\r\n\r\n"
                    b"[INPUT]\r\nKeyOverlay=36,0,0,0\r\n")
    assert main(["preset", "depth", "--reshade-ini", str(ini), "--from", str(game / "depth-settings.ini")]) == 1
    assert "wrong: set RESHADE_DEPTH_INPUT_IS_REVERSED=1 in ReShade.ini" in capsys.readouterr().out
    assert main(["preset", "depth", "--reshade-ini", str(ini), "--from", str(game / "depth-settings.ini"),
                 "--write"]) == 0
    text = ini.read_bytes().decode()
    assert "RESHADE_DEPTH_INPUT_IS_REVERSED=1,OTHER_SETTING=3," in text and "KeyOverlay=36,0,0,0\r\n" in text
    assert "EffectSearchPaths=.\\reshade-shaders\\Shaders\\**\r\n" in text and "\n" not in text.replace("\r\n", "")
    assert main(["preset", "depth", "--reshade-ini", str(ini), "--from", str(game / "depth-settings.ini")]) == 0
    # Merged into the user's preset: their effects stay, SSILVB joins.
    user = tmp_path / "user.ini"
    user.write_bytes(USER_PRESET.encode())
    assert main(["preset", "merge", str(game / "SSILVB.ini"), str(user)]) == 0
    p = read_preset(user)
    assert p.root["Techniques"][0].startswith("SSILVB@SSILVB.fx,SMAA@SMAA.fx")
    assert p.uniforms("SSILVB.fx")["SSILVB_FovY"] == (u["SSILVB_FovY"][0], f"{user}:20")
    # The preset still overrides ReShade.ini's depth setting: depth says so.
    assert main(["preset", "depth", "--reshade-ini", str(ini), "--from", str(game / "depth-settings.ini"),
                 "--preset", str(user)]) == 1
    assert "wrong, set by the preset" in capsys.readouterr().out


def test_preset_create_refuses_to_guess(tmp_path, capsys):
    """box-corner's walls all face along view axes: its FOV cannot be measured, so create stops and says which
    flag supplies it, and writes nothing."""
    from harness.cli import main
    frame = _stripped_capture(tmp_path, "box-corner")
    game = tmp_path / "Corner"
    assert main(["preset", "create", str(game), str(frame), "--budget-ms", "100", "--repeat", "1"]) == 2
    err = capsys.readouterr().err
    assert "could not tell camera.fov_y_degrees" in err and "give --fov" in err
    assert not game.exists() and not list(tmp_path.glob(".Corner*"))
    assert main(["preset", "merge", str(REPO / "presets" / "README.md"), str(tmp_path / "none.ini")]) == 2
