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
