"""Property-based tests: every file the harness reads is untrusted. Random and mutated FX sources, presets and
captures end in success or in the harness's own error naming the file (and line), never in another exception,
a hang or a crash."""
from __future__ import annotations

import json
import shutil

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from harness import fx
from harness.capture import load_capture
from harness.errors import CaptureError, FxError, PresetError
from harness.fx.parse import parse
from harness.fx.preprocess import Preprocessed
from harness.preset import read_preset
from harness.run import DEFAULT_EFFECT, INCLUDE_DIRS, REPO, parse_uniform_value

PRE = fx.preprocess(DEFAULT_EFFECT, fx.reshade_macros(64, 36), INCLUDE_DIRS)
EFFECT = parse(PRE, "SSILVB.fx")
SLOW = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
FAST = settings(max_examples=300, deadline=None)

fragments = st.sampled_from(["{", "}", ";", "<", ">", "=", "\"", "(", ")", ",", "texture", "sampler", "uniform",
                             "technique", "pass", "Format", "Width", "1.0", "-", "/", "0", "\\0", "RenderTarget",
                             "PixelShader", "float3(", "#", "\n", " "])


@st.composite
def mutated_text(draw, text: str):
    """The expanded SSILVB.fx with a few deletions, insertions and duplications."""
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.integers(0, len(text)))
        op = draw(st.sampled_from(["delete", "insert", "duplicate"]))
        n = draw(st.integers(1, 40))
        if op == "delete":
            text = text[:i] + text[i + n:]
        elif op == "insert":
            text = text[:i] + draw(fragments) + text[i:]
        else:
            text = text[:i] + text[i:i + n] + text[i:]
    return text


@FAST
@given(mutated_text(PRE.text))
def test_parser_on_mutated_sources(text):
    lines = text.split("\n")
    pre = Preprocessed(text, [("SSILVB.fx", i + 1) for i in range(len(lines))])
    try:
        parse(pre, "SSILVB.fx")
    except FxError as e:
        assert "SSILVB.fx" in str(e) or "technique" in str(e)


@SLOW
@given(st.text(min_size=0, max_size=400))
def test_whole_front_end_on_random_files(tmp_path_factory, text):
    d = tmp_path_factory.mktemp("fx")
    p = d / "random.fx"
    p.write_text(text)
    try:
        eff = fx.load_effect(p, fx.reshade_macros(16, 16))
        if eff.techniques:
            fx.compile_technique(eff)
    except FxError as e:
        assert "random.fx" in str(e) or "entry point" in str(e) or "technique" in str(e) or "spirv" in str(e)


@FAST
@given(st.text(max_size=300))
def test_preset_reader_on_random_text(tmp_path_factory, text):
    p = tmp_path_factory.mktemp("ini") / "p.ini"
    p.write_text(text)
    try:
        pr = read_preset(p)
        for name, (value, where) in pr.uniforms("SSILVB.fx").items():
            if name in EFFECT.uniforms:
                parse_uniform_value(EFFECT.uniforms[name], value, where)
        pr.definitions("SSILVB.fx")
    except PresetError as e:
        assert "p.ini" in str(e)


@FAST
@given(st.sampled_from(sorted(EFFECT.uniforms)), st.text(max_size=30))
def test_uniform_values_are_checked(name, text):
    u = EFFECT.uniforms[name]
    try:
        v = parse_uniform_value(u, text, "p.ini:3")
        assert len(v) == u.size
    except PresetError as e:
        assert str(e).startswith("p.ini:3: ")


json_values = st.recursive(st.none() | st.booleans() | st.integers(-10**12, 10**12) | st.floats()
                           | st.text(max_size=20),
                           lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=8), c, max_size=3),
                           max_leaves=6)


@SLOW
@given(st.sampled_from(["width", "height", "camera", "reshade_depth", "colour", "depth", "references", "format",
                        "version"]), json_values)
def test_capture_loader_on_mutated_metadata(tmp_path_factory, key, value):
    d = tmp_path_factory.mktemp("cap") / "pole"
    shutil.copytree(REPO / "captures" / "pole", d)
    meta = json.loads((d / "capture.json").read_text())
    meta[key] = value
    (d / "capture.json").write_text(json.dumps(meta))
    try:
        load_capture(d)
    except CaptureError as e:
        assert str(d) in str(e)


@SLOW
@given(st.sampled_from(["colour.exr", "depth.exr", "reference_ao.exr", "capture.json"]), st.floats(0, 1),
       st.binary(max_size=64))
def test_capture_loader_on_damaged_files(tmp_path_factory, name, keep, junk):
    d = tmp_path_factory.mktemp("cap") / "pole"
    shutil.copytree(REPO / "captures" / "pole", d)
    data = (d / name).read_bytes()
    (d / name).write_bytes(data[: int(len(data) * keep)] + junk)
    try:
        load_capture(d)
    except CaptureError as e:
        assert name in str(e) or "capture.json" in str(e)


@SLOW
@given(st.sampled_from(["spv", "json"]), st.floats(0, 1), st.binary(max_size=64))
def test_spirv_cache_entries_damaged_any_way_are_rebuilt(tmp_path_factory, monkeypatch, which, keep, junk):
    """Random bytes in a cached module or its sidecar: the module is rebuilt, valid, and the same as before."""
    from harness.fx import hlsl
    cache = tmp_path_factory.mktemp("cache")
    monkeypatch.setenv("XDG_CACHE_HOME", str(cache))
    source = "float4 PS(float4 p : SV_Position) : SV_Target { return p * 0.5; }\n"
    first = hlsl.compile_entry(source, "frag", "PS")
    for f in (cache / "ssilvb" / "spirv").glob(f"*.{which}"):
        data = f.read_bytes()
        f.write_bytes(data[: int(len(data) * keep)] + junk)
    again = hlsl.compile_entry(source, "frag", "PS")
    assert again.spirv == first.spirv and again.reflection == first.reflection
