"""ReShade's overlay lists only the user-facing settings: the macros SSILVB tests before defining them, as
ReShade's preprocessor collects them (harness/fx/overlay.py), are exactly the settings README's Options table
gives without a leading underscore, for the effect and both baselines, on ReShade 5+ and vkBasalt's macros."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from harness.fx.overlay import listed_definitions
from harness.fx.preprocess import reshade_macros

REPO = Path(__file__).resolve().parents[2]
SHADERS = REPO / "shaders"


def documented() -> set[str]:
    text = (REPO / "README.md").read_text()
    table = text[text.index("### Options"):text.index("### What it skips")]
    return {n for row in table.splitlines() if row.startswith("| `")
            for n in re.findall(r"`(\w+)`", row.split("|")[1])}


@pytest.mark.parametrize("effect", ["SSILVB.fx", "baselines/GTAO.fx", "baselines/HBIL.fx"])
@pytest.mark.parametrize("bit_depth", [8, None])
def test_the_overlay_lists_only_user_settings(effect, bit_depth):
    listed = listed_definitions(SHADERS / effect, [SHADERS], reshade_macros(1920, 1080, bit_depth))
    user = {n for n in documented() if not n.startswith("_")}
    assert user == {"SSILVB_FEATURES", "SSILVB_HALF_RES", "SSILVB_DEPTH_MIPS", "SSILVB_DEBUG"}
    assert sorted(listed) == sorted(user)
    assert all(n.startswith("_SSILVB_") for n in documented() - user)


def test_the_reader_collects_as_reshade_does(tmp_path):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "Head.fxh").write_text(
        "#ifndef HEAD_GUARD_FXH\n#define HEAD_GUARD_FXH\n#ifndef _HIDDEN_KNOB\n#define _HIDDEN_KNOB 1\n#endif\n"
        "#endif\n")
    (tmp_path / "a.fx").write_text(
        '#define DEFINED_FIRST 1\n#if DEFINED_FIRST\n#endif\n#include "inc/Head.fxh"\n#include "inc/Head.fxh"\n'
        "#ifdef SHORT\n#endif\n#if defined(LISTED_SETTING) && LISTED_SETTING > 2\n#endif\n"
        "#if 0\n#ifndef INACTIVE_SETTING\n#endif\n#elif defined(ELIF_SETTING)\n#else\n#endif\n"
        "#ifndef BUFFER_SOMETHING\n#endif\n#ifdef RESHADE_DEPTH_X\n#endif\n#ifdef MY_INCLUDE_PATH\n#endif\n")
    got = listed_definitions(tmp_path / "a.fx", [], {"__RESHADE__": "60000"})
    # The guard is tested before it is defined (the second include finds it defined); the underscore, short,
    # BUFFER_, RESHADE_ and INCLUDE_ names are hidden; an inactive branch tests nothing.
    assert got == ["HEAD_GUARD_FXH", "LISTED_SETTING", "ELIF_SETTING"]


def test_each_technique_names_its_own_textures():
    """ReShade shares same-named textures between loaded effects: SSILVB and its baselines share only the back
    buffer and depth, whatever their settings."""
    from harness.run import collect_definitions, compile_effect
    names = {}
    for effect in ["SSILVB.fx", "baselines/GTAO.fx", "baselines/HBIL.fx"]:
        for half in ("0", "1"):
            defs = collect_definitions(64, 32, None, {}, {"SSILVB_HALF_RES": half})
            c = compile_effect(SHADERS / effect, 64, 32, defs)
            shared = {n for n, t in c.effect.textures.items() if t.semantic}
            assert shared == {"SSILVB_ColorTex", "SSILVB_DepthTex"}
            names.setdefault(effect, set()).update(set(c.effect.textures) - shared)
    a, b, c = names.values()
    assert a and b and c and not (a & b or a & c or b & c)
    assert all(n.startswith("SSILVB_GTAO_") for n in b) and all(n.startswith("SSILVB_HBIL_") for n in c)


def test_the_effect_and_a_baseline_run_side_by_side(gpu):
    """SSILVB.fx and GTAO.fx in one technique list, GTAO at half resolution: each effect's textures hold what it
    rendered alone (GTAO renders over SSILVB's frame, so only SSILVB's are compared whole). With shared names,
    GTAO would have rendered into SSILVB's, as two copies of one effect do here."""
    from conftest import synthetic_capture
    from harness import run_effect
    from harness.run import run_effects
    cap, _ = synthetic_capture("demo-room", 64, 36, 60.0, "reversed")
    ssilvb, gtao = SHADERS / "SSILVB.fx", SHADERS / "baselines" / "GTAO.fx"
    alone = run_effect(cap, ssilvb, device=gpu, repeat=1, warmup=0).outputs
    both = run_effects(cap, [(ssilvb, {}, {}), (gtao, {"SSILVB_HALF_RES": "1"}, {})], device=gpu)
    assert not set(both[0]) - {"final"} & set(both[1]) - {"final"}
    for name in set(alone) - {"final"}:
        assert np.array_equal(both[0][name], alone[name]), name
    assert np.array_equal(both[0]["final"], alone["final"])
    # The same effect twice shares every texture: the second run's AO overwrites the first's.
    twice = run_effects(cap, [(ssilvb, {}, {"SSILVB_Radius": "0.3"}), (ssilvb, {}, {"SSILVB_Radius": "3"})],
                        device=gpu)
    assert np.array_equal(twice[0]["SSILVB_DenoisedTex"], twice[1]["SSILVB_DenoisedTex"])
    assert not np.array_equal(twice[0]["SSILVB_DenoisedTex"], alone["SSILVB_DenoisedTex"])
