"""The FX front end: declarations read from the .fx, errors against the .fx file and line, the supported
subset's limits, spirv-val on every module, and the SPIR-V cache."""
from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import pytest

from harness import fx
from harness.errors import FxError
from harness.fx import hlsl
from harness.run import DEFAULT_EFFECT, INCLUDE_DIRS

GOOD_TAIL = """
texture T { Width = 8; Height = 8; Format = R32F; };
void VS(in uint id : SV_VertexID, out float4 p : SV_Position, out float2 uv : TEXCOORD)
{ uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0); p = float4(uv * float2(2, -2) + float2(-1, 1), 0, 1); }
"""


def load(text: str, tmp_path: Path, name="e.fx", defs=None):
    p = tmp_path / name
    p.write_text(text)
    return fx.load_effect(p, {**fx.reshade_macros(64, 32), **(defs or {})})


def test_ssilvb_declarations_come_from_the_fx():
    eff = fx.load_effect(DEFAULT_EFFECT, fx.reshade_macros(320, 180))
    tech = eff.technique()
    assert tech.name == "SSILVB"
    assert [p.name for p in tech.passes][:2] == ["ViewDepth", "Normals"]
    for p in tech.passes:  # each pass is named after what it produces (entry point and render targets)
        assert p.pixel_shader == f"PS_{p.name}"
        assert all(rt.startswith(f"SSILVB_{p.name}") and rt.endswith("Tex") for rt in p.render_targets)
        assert not p.render_targets or p.render_targets[0] == f"SSILVB_{p.name}Tex"
    assert eff.textures["SSILVB_ViewDepthTex"].format == "R32F"
    assert (eff.textures["SSILVB_NormalsTex"].width, eff.textures["SSILVB_NormalsTex"].height) == (320, 180)
    assert eff.textures["SSILVB_DepthTex"].semantic == "DEPTH"
    assert eff.samplers["sSSILVB_ViewDepthTex"].mag_filter == "POINT"
    dbg = eff.uniforms["SSILVB_DebugView"]
    assert dbg.annotations["ui_items"].split("\0")[:3] == ["Off", "View depth", "Normals"]
    assert eff.uniforms["SSILVB_FovY"].default == [60.0]
    for u in eff.uniforms.values():
        if u.source is None:
            assert {"ui_label", "ui_tooltip", "ui_category"} <= set(u.annotations), u.name


def test_the_effect_declares_its_results():
    """Where each result lives comes from the effect's `output` annotations: the harness hard-codes no texture
    or channel of SSILVB's, and the baselines and the fetch-only twin declare what they make."""
    def declared(path=DEFAULT_EFFECT, **defs):
        return fx.load_effect(path, {**fx.reshade_macros(64, 32), **defs}, INCLUDE_DIRS).outputs()
    assert declared() == {"indirect": ("SSILVB_DenoisedTex", [0, 1, 2]), "ao": ("SSILVB_DenoisedTex", [3]),
                          "noisy_indirect": ("SSILVB_SlicesTex", [0, 1, 2]), "noisy_ao": ("SSILVB_SlicesTex", [3])}
    assert set(declared(SSILVB_DEBUG="1")) >= {"ao", "sky_pixels", "nonew_samples", "offscreen_samples"}
    gtao = DEFAULT_EFFECT.parent / "baselines" / "GTAO.fx"
    assert set(declared(gtao)) == {"ao", "noisy_ao"}  # no indirect light
    assert declared(_SSILVB_FETCH_ONLY="1") == {}  # no image
    views = fx.load_effect(DEFAULT_EFFECT, fx.reshade_macros(64, 32)).views()
    assert views == {"ambient_share": ("SSILVB_DebugView", 9), "albedo": ("SSILVB_DebugView", 10),
                     "without_bounce": ("SSILVB_IndirectStrength", 0)}


def test_a_bad_output_annotation_is_an_error(tmp_path):
    src = GOOD_TAIL.replace("texture T {", 'texture T < output = "ao:x"; > {')
    eff = load(src + "technique X { pass P { VertexShader = VS; PixelShader = VS; } }", tmp_path)
    with pytest.raises(FxError, match=r"e.fx:\d+: output annotation item 'ao:x' is not name:channels"):
        eff.outputs()


def test_every_module_is_valid_spirv():
    eff = fx.load_effect(DEFAULT_EFFECT, fx.reshade_macros(320, 180))
    mods = fx.compile_technique(eff)
    assert mods
    with tempfile.TemporaryDirectory() as tmp:
        for (_, entry), m in mods.items():
            p = Path(tmp) / f"{entry}.spv"
            p.write_bytes(m.spirv)
            r = subprocess.run(["spirv-val", "--target-env", "vulkan1.1", str(p)], capture_output=True, text=True)
            assert r.returncode == 0, f"{entry}: {r.stdout}{r.stderr}"


def test_second_compile_invokes_no_compiler(monkeypatch, tmp_path):
    monkeypatch.setenv("SSILVB_CACHE_DIR", str(tmp_path / "cache"))
    eff = fx.load_effect(DEFAULT_EFFECT, fx.reshade_macros(96, 54))
    first = fx.compile_technique(eff)
    assert not any(m.cached for m in first.values())

    def no_compiler(cmd, *a, **k):
        if "glslangValidator" in str(cmd[0]) and "--version" not in cmd:
            raise AssertionError("compiler invoked on a cached configuration")
        return subprocess.run.__wrapped__(cmd, *a, **k)
    real = subprocess.run
    no_compiler.__wrapped__ = real
    monkeypatch.setattr(hlsl.subprocess, "run", lambda cmd, *a, **k: no_compiler(cmd, *a, **k))
    second = fx.compile_technique(eff)
    assert all(m.cached for m in second.values())
    assert {k: m.spirv for k, m in first.items()} == {k: m.spirv for k, m in second.items()}


def test_compile_error_names_fx_file_and_line(tmp_path):
    src = GOOD_TAIL + """
float4 PS(float4 p : SV_Position) : SV_Target
{
    return undefined_thing;
}
technique X { pass { VertexShader = VS; PixelShader = PS; } }
"""
    eff = load(src, tmp_path)
    with pytest.raises(FxError) as e:
        fx.compile_technique(eff)
    line = src.splitlines().index("    return undefined_thing;") + 1
    assert f"e.fx:{line}:" in str(e.value) and "undefined_thing" in str(e.value)


def test_error_in_a_header_names_the_header(tmp_path):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "h.fxh").write_text("float f()\n{\n    return 1.0 +;\n}\n")
    src = '#include "inc/h.fxh"\n' + GOOD_TAIL + """
float4 PS(float4 p : SV_Position) : SV_Target { return f(); }
technique X { pass { VertexShader = VS; PixelShader = PS; } }
"""
    eff = load(src, tmp_path)
    with pytest.raises(FxError, match=r"h\.fxh:3:"):
        fx.compile_technique(eff)


def test_preprocessor_errors_name_file_and_line(tmp_path):
    with pytest.raises(FxError, match=r"e\.fx:3: '#error' : too old"):
        load("#if 1\n\n#error \"too old\"\n#endif\n", tmp_path)
    with pytest.raises(FxError, match=r"e\.fx:1:.*missing\.fxh"):
        load('#include "missing.fxh"\n', tmp_path)


@pytest.mark.parametrize("snippet, message", [
    ("technique X { pass { ComputeShader = CS<8, 8>; } }", "ComputeShader = CS, but the effect has no function CS"),
    ("technique X { pass { ComputeShader = CS<64, 64>; } }", "at most 1024 in all"),
    ("storage2D S { Texture = Nowhere; };", "storage S names 'Nowhere', which is not a texture"),
    ("storage3D S { Texture = T; };", "'storage3D' is outside the supported subset"),
    ("void f() { atomicAdd(s, int2(0, 0), 1); }", "'atomicAdd' (atomics) is outside the supported subset"),
    ("texture1D L { Width = 4; };", "'texture1D' is outside the supported subset"),
    ("sampler sT { Texture = T; AddressU = SIDEWAYS; };", "AddressU must be one of"),
    ("texture U { Width = 4; Height = 4; Format = RGB9E5; };", "texture format 'RGB9E5'"),
    ("uniform float A[4];", "uniform arrays are outside the supported subset"),
    ("float4 g(sampler2D s, float2 uv) { return tex2Dgather(s, uv, 0); }",
     "tex2Dgather on 's': the harness supports tex2Dgather only on samplers declared at file scope"),
    ("float4 g(sampler2D s) { return tex2Dfetch(s, int2(0, 0)); }", "only on samplers declared at file scope"),
    ("technique X { pass { VertexShader = VS; PixelShader = PS; RenderTarget = Nope; } }",
     "renders to undeclared texture 'Nope'"),
    ("texture T2 { Width = 8; Height = 8; Format = R32F; };\ntexture T2 { Width = 8; Height = 8; };",
     "'T2' is declared twice"),
])
def test_outside_the_subset_is_a_clear_error(tmp_path, snippet, message):
    src = GOOD_TAIL + "\n\n" + snippet + "\n"
    with pytest.raises(FxError) as e:
        load(src, tmp_path)
    assert message in str(e.value)
    line = len((GOOD_TAIL + "\n\n").splitlines()) + 1
    assert f"e.fx:{line}" in str(e.value) or f"e.fx:{line + 1}" in str(e.value)


def test_values_and_annotations(tmp_path):
    eff = load(GOOD_TAIL + r'''
uniform float3 C < ui_type = "color"; ui_label = "A" "B"; ui_tooltip = "line\nbreak"; > = float3(1, 2.5, -3);
uniform int2 I = { 1, 2 };
uniform bool B = true;
texture Q { Width = BUFFER_WIDTH / 3 * 2; Height = (BUFFER_HEIGHT + 1) / 2; MipLevels = 3; Format = RG16F; };
''', tmp_path)
    c = eff.uniforms["C"]
    assert c.type_name == "float3" and c.default == [1.0, 2.5, -3.0]
    assert c.annotations["ui_label"] == "AB" and c.annotations["ui_tooltip"] == "line\nbreak"
    assert eff.uniforms["I"].default == [1, 2] and eff.uniforms["B"].default == [True]
    q = eff.textures["Q"]
    assert (q.width, q.height, q.mip_levels, q.format) == (64 // 3 * 2, 16, 3, "RG16F")


def test_direct3d9_is_refused_with_a_clear_error():
    defs = {**fx.reshade_macros(64, 36), "__RENDERER__": "0x9300"}
    with pytest.raises(FxError, match=r"Host\.fxh:\d+: '#error' : SSILVB needs integer operations"):
        fx.load_effect(DEFAULT_EFFECT, defs, [DEFAULT_EFFECT.parent])


def test_an_unchanged_effect_is_reused_in_process(tmp_path, monkeypatch):
    """compile_effect preprocesses an effect once per process and set of definitions; editing any source
    file (new size or modification time) makes it preprocess again."""
    import shutil

    from harness import run
    src = tmp_path / "fx"
    shutil.copytree(DEFAULT_EFFECT.parent, src)
    calls = []
    real = fx.preprocess

    def counted_load_effect(path, definitions, include_dirs=()):
        calls.append(1)
        return fx.parse(real(Path(path), definitions, list(include_dirs)), str(path))
    monkeypatch.setattr(fx, "load_effect", counted_load_effect)
    defs = fx.reshade_macros(96, 54)
    first = run.compile_effect(src / "SSILVB.fx", definitions=defs)
    second = run.compile_effect(src / "SSILVB.fx", definitions=defs)
    assert len(calls) == 1 and second.effect is first.effect and second.cached
    run.compile_effect(src / "SSILVB.fx", definitions={**defs, "SSILVB_HALF_RES": "1"})
    assert len(calls) == 2
    inc = src / "SSILVB" / "Bitmask.fxh"
    inc.write_text(inc.read_text() + "\n// edited\n")
    third = run.compile_effect(src / "SSILVB.fx", definitions=defs)
    assert len(calls) == 3 and third.effect is not first.effect


@pytest.mark.parametrize("body, bad", [
    ("return 1.0; float x = 2.0;", True),
    ("for (int i = 0; i < 2; i++) { continue; v += 1.0; }", True),
    ("for (int i = 0; i < 2; i++) { break; v += 1.0; }", True),
    ("if (v > 0.5) { discard; v = 0.0; }", True),
    ("if (v > 0.5) return 0.0; v *= 2.0;", False),  # a conditional jump: what follows is reachable
    ("for (int i = 0; i < 2; i++) { if (v > 1.0) break; v += 1.0; }", False),
    ("{ v += 1.0; }", False),  # the block ends with the template's return
], ids=["return", "continue", "break", "discard", "if-return", "if-break", "last"])
def test_unreachable_code_is_an_error_as_in_reshade(tmp_path, body, bad):
    """ReShade's compiler rejects statements after return, break, continue or discard in the same block; the
    front end rejects them too (glslang would not), naming the file and the line of the unreachable code."""
    src = GOOD_TAIL + "float PS(float4 vpos : SV_Position) : SV_Target\n{\n    float v = vpos.x;\n    " + body + \
        "\n    return v;\n}\ntechnique X { pass P { VertexShader = VS; PixelShader = PS; } }\n"
    if bad:
        with pytest.raises(FxError, match=r"e.fx:\d+: unreachable code after"):
            load(src, tmp_path)
    else:
        load(src, tmp_path)


def test_every_bench_configuration_compiles_under_reshade_rules():
    from harness.bench.configs import builtin
    from harness.run import INCLUDE_DIRS
    for c in builtin().values():
        for debug in ("0", "1"):
            fx.load_effect(c.effect, {**fx.reshade_macros(64, 36), **c.defines, "SSILVB_DEBUG": debug}, INCLUDE_DIRS)


def test_a_pass_naming_a_missing_shader_is_an_error(tmp_path):
    src = ("void VS(in uint id : SV_VertexID, out float4 pos : SV_Position) { pos = 0; }\n"
           "technique T\n{\n    pass Show { VertexShader = VS; PixelShader = PS_Nope; }\n}\n")
    with pytest.raises(FxError, match=r"e.fx:4: pass Show: PixelShader = PS_Nope, but the effect has no function"):
        load(src, tmp_path)


def test_an_escaped_quote_in_an_annotation_string(tmp_path):
    eff = load('uniform float X < ui_tooltip = "say \\"hi\\" \\\\ twice"; > = 1.0;\n' + GOOD_TAIL, tmp_path)
    assert eff.uniforms["X"].annotations["ui_tooltip"] == 'say "hi" \\ twice'


def test_an_unclosed_bracket_in_a_header_is_reported_where_it_is(tmp_path):
    (tmp_path / "inc").mkdir()
    (tmp_path / "inc" / "h.fxh").write_text("// a helper\nfloat helper( { return 1; }\n")
    with pytest.raises(FxError, match=r"h\.fxh:2: '\(' is never closed"):
        load('#include "inc/h.fxh"\n' + GOOD_TAIL, tmp_path)
    with pytest.raises(FxError, match=r"e\.fx:1: '\[' at .*e\.fx:1 is closed by '\)'"):
        load("float a[2);\n" + GOOD_TAIL, tmp_path)
