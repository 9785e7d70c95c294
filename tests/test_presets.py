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


@pytest.mark.parametrize("path", sorted((REPO / "presets").glob("*.ini")), ids=lambda p: p.name)
def test_shipped_presets_name_only_what_the_effect_declares(path):
    pr = read_preset(path)
    eff = fx.load_effect(DEFAULT_EFFECT, {**fx.reshade_macros(320, 180), **pr.definitions("SSILVB.fx")})
    values = pr.uniforms("SSILVB.fx")
    assert values, f"{path.name} sets no SSILVB uniform"
    for name, (text, where) in values.items():
        assert name in eff.uniforms, f"{where}: {name} is not declared by SSILVB.fx"
        parse_uniform_value(eff.uniforms[name], text, where)  # raises when out of the annotated range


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
