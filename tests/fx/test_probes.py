"""Probe effects, one construct of ReShade's FX language each (tests/data/probes/), run through the harness
and checked against the output they must give. They are the shape community effects have: ReShade.fxh,
namespaces, #pragma once."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness.capture import load_capture, synth
from harness.errors import FxError
from harness.run import run_effect

REPO = Path(__file__).resolve().parents[2]
PROBES = REPO / "tests" / "data" / "probes"


@pytest.fixture(scope="module")
def frame():
    return synth.capture("demo-room", 32, 18, ao_radius=None)


def test_namespaces_resolve_as_in_reshade(frame, gpu):
    res = run_effect(frame, PROBES / "namespaces.fx", device=gpu, repeat=1, warmup=0)
    out = res.outputs["Out"]
    assert np.allclose(out[..., 0], 1.5) and np.allclose(out[..., 1], 0.25) and np.allclose(out[..., 3], 3.0)
    assert np.allclose(out[..., 2], frame.colour[..., 0], atol=1e-3)  # ReShade::BackBuffer is the frame
    res = run_effect(frame, PROBES / "namespaces.fx", uniforms={"Gain": "1.0"}, device=gpu, repeat=1, warmup=0)
    assert np.allclose(res.outputs["Out"][..., 0], 0.5)


def test_pragma_once_includes_a_header_once(frame, gpu):
    res = run_effect(frame, PROBES / "once" / "once.fx", device=gpu, repeat=1, warmup=0)
    assert np.allclose(res.outputs["Out"][..., 0], 0.75)


def test_a_pragma_once_header_keeps_its_line_numbers(tmp_path):
    """The guard the harness writes for #pragma once adds no line: an error still names its own line."""
    (tmp_path / "h.fxh").write_text("#pragma once\nstatic const float A = 1.0;\nstatic const float B = undefined_x;\n")
    (tmp_path / "e.fx").write_text('#include "h.fxh"\n#include "ReShade.fxh"\nfloat4 PS(float4 p : SV_Position) : '
                                   "SV_Target { return B; }\ntechnique T { pass { VertexShader = PostProcessVS; "
                                   "PixelShader = PS; } }\n")
    from harness.run import compile_effect
    with pytest.raises(FxError, match=r"h\.fxh:3"):
        compile_effect(tmp_path / "e.fx", 16, 16)


SETTINGS = [
    {},
    {"RESHADE_DEPTH_INPUT_IS_REVERSED": "0"},
    {"RESHADE_DEPTH_INPUT_IS_REVERSED": "0", "RESHADE_DEPTH_INPUT_IS_LOGARITHMIC": "1"},
    {"RESHADE_DEPTH_INPUT_IS_LOGARITHMIC": "1"},
    {"RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN": "1", "RESHADE_DEPTH_INPUT_IS_MIRRORED": "1"},
    {"RESHADE_DEPTH_LINEARIZATION_FAR_PLANE": "10000000.0"},
    {"RESHADE_DEPTH_LINEARIZATION_FAR_PLANE": "50.0", "RESHADE_DEPTH_MULTIPLIER": "0.9"},
    {"RESHADE_DEPTH_INPUT_X_SCALE": "0.5", "RESHADE_DEPTH_INPUT_Y_SCALE": "0.75", "RESHADE_DEPTH_INPUT_X_OFFSET": "0.2",
     "RESHADE_DEPTH_INPUT_Y_OFFSET": "-0.1"},
    {"RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET": "3", "RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET": "-2"},
]


@pytest.mark.parametrize("defs", SETTINGS, ids=lambda d: ",".join(f"{k[14:]}={v}" for k, v in d.items()) or "defaults")
def test_reshade_fxh_linearises_depth_as_ssilvb_does(defs, gpu):
    """ReShade::GetLinearizedDepth and SSILVB's linearisation of the same texel agree within 1e-6 under every
    depth setting; without a lookup offset both equal ReShade's formula in float64 (to float32 rounding)."""
    cap = load_capture(REPO / "captures" / "game-ao")  # logarithmic standard depth: values in the whole range
    res = run_effect(cap, PROBES / "depth.fx", defines=defs, device=gpu, repeat=1, warmup=0,
                     include_dirs=[REPO / "shaders"])
    out = res.outputs["Out"]
    assert np.abs(out[..., 0] - out[..., 1]).max() <= 1e-6
    if not any("OFFSET" in k or "SCALE" in k for k in defs):
        from harness.capture.calibrate import FAR_KEY, FLAG_KEYS
        s = {**cap.reshade_depth, **{k: float(v) for k, v in defs.items()}}  # the capture's, then -D's
        raw = cap.depth.astype(np.float64) * s.get("RESHADE_DEPTH_MULTIPLIER", 1)
        if s.get(FLAG_KEYS["upside_down"]):
            raw = raw[::-1]
        if s.get(FLAG_KEYS["mirrored"]):
            raw = raw[:, ::-1]
        d = np.expm1(raw * np.log1p(0.01)) / 0.01 if s.get(FLAG_KEYS["logarithmic"]) else raw
        d = 1 - d if s.get(FLAG_KEYS["reversed"], 1) else d
        far = s.get(FAR_KEY, 1000.0)
        den = far - d * (far - 1)
        lin = d / den  # ReShade's formula as written, in float64
        # float32 holds d to 6e-8 (a few roundings on the way: 8 of them), and dlin/dd = F / den^2: near the far
        # plane of a standard buffer that is the float32 result's own uncertainty, whoever computes it
        tol = 1e-6 + 8 * 6e-8 * far / den ** 2
        assert (np.abs(out[..., 0] - lin) <= tol).all(), np.abs(out[..., 0] - lin).max()


def test_uniform_sources_advance_frame_by_frame(frame, gpu):
    """Five frames at 10 ms: framecount 4 and timer 40 ms on the last, pingpong up at 6 per second, random
    within its annotated range, depth ready, no key pressed, the mouse at the centre; an additive target
    counts the frames."""
    res = run_effect(frame, PROBES / "sources.fx", device=gpu, frames=5, frame_ms=10.0)
    v, acc = res.outputs["Values"][0], res.outputs["Accum"][0, 0, 0]
    assert np.allclose(v[0], [10.0, 4.0, 40.0, 0.04]) and len(res.timings) == 5
    assert 10 <= v[1, 0] <= 20 and v[1, 0] == int(v[1, 0])
    assert np.isclose(v[1, 1], 4 * 0.01 * 6.0) and v[1, 2] == 1.0 and v[1, 3] == 1.0
    assert np.allclose(v[2], [0.0, 16.0, 9.0, 2000.0]) and acc == 5.0
    assert res.sources["uniforms"]["FrameCount"] == "runtime (framecount)" and res.uniforms["FrameCount"] == [4]
    assert res.uniforms["Random"] == [int(v[1, 0])]  # the value recorded is the one the last frame was fed
    again = run_effect(frame, PROBES / "sources.fx", device=gpu, frames=5, frame_ms=10.0)
    assert np.array_equal(again.outputs["Values"], res.outputs["Values"])  # seeded: the same on every run


def test_an_unknown_source_is_an_error_not_a_zero(tmp_path, frame, gpu):
    (tmp_path / "e.fx").write_text('#include "ReShade.fxh"\nuniform float X < source = "heartbeat"; >;\n'
                                   "float4 PS(float4 p : SV_Position) : SV_Target { return X; }\n"
                                   "technique T { pass { VertexShader = PostProcessVS; PixelShader = PS; } }\n")
    with pytest.raises(FxError, match=r"e\.fx:2: uniform X: source = 'heartbeat' is not a source"):
        run_effect(frame, tmp_path / "e.fx", device=gpu, repeat=1, warmup=0)


def test_techniques_one_by_name_or_all_in_order(frame, gpu):
    c = frame.colour
    first = run_effect(frame, PROBES / "techniques.fx", device=gpu, repeat=1, warmup=0).outputs["final"]
    assert np.allclose(first[..., :3], c * 0.5, atol=2e-3)
    alone = run_effect(frame, PROBES / "techniques.fx", technique="AddShared", device=gpu, repeat=1, warmup=0)
    assert np.allclose(alone.outputs["final"][..., :3], c, atol=2e-3)
    both = run_effect(frame, PROBES / "techniques.fx", technique="all", device=gpu, repeat=1, warmup=0)
    assert np.allclose(both.outputs["final"][..., :3], c * 0.5 + 0.125, atol=2e-3)
    assert list(both.pass_ms) == ["Halve.pass0", "Halve.pass1", "AddShared.pass0"]
    with pytest.raises(FxError, match="no technique named 'Nope' .declared: Halve, AddShared"):
        run_effect(frame, PROBES / "techniques.fx", technique="Nope", device=gpu, repeat=1, warmup=0)


def test_a_windows_include_path(frame, gpu):
    out = run_effect(frame, PROBES / "windows_include.fx", device=gpu, repeat=1, warmup=0).outputs["Out"]
    assert np.allclose(out[..., 0], 0.375)


def test_texture_sizes_from_float_expressions_and_static_consts(frame, gpu):
    res = run_effect(frame, PROBES / "texture_sizes.fx", device=gpu, repeat=1, warmup=0)
    assert res.outputs["Out"].shape[:2] == (8, 16) and res.outputs["Small"].shape[:2] == (4, 4)
    assert np.all(res.outputs["Out"] == 1.0) and np.all(res.outputs["Small"] == 1.0)


def test_a_user_overload_of_an_intrinsic(frame, gpu):
    out = run_effect(frame, PROBES / "overload.fx", device=gpu, repeat=1, warmup=0).outputs["Out"]
    assert np.allclose(out[..., 0], 0.5)


def test_a_second_depth_texture_is_the_depth_buffer(frame, gpu):
    out = run_effect(frame, PROBES / "second_depth.fx", device=gpu, repeat=1, warmup=0).outputs["Out"]
    assert np.array_equal(out[..., 0], out[..., 1]) and out[..., 1].max() > 0  # one depth buffer, not a zero


def test_the_stringizing_operator_is_a_clear_error(tmp_path):
    from harness.run import compile_effect
    (tmp_path / "s.fx").write_text('#include "ReShade.fxh"\n#define NAME(x) #x\n'
                                   "uniform float V < ui_label = NAME(v); >;\n"
                                   "float4 PS(float4 p : SV_Position) : SV_Target { return V; }\n"
                                   "technique T { pass { VertexShader = PostProcessVS; PixelShader = PS; } }\n")
    with pytest.raises(FxError, match=r"s\.fx:3: .*stringizing operator"):
        compile_effect(tmp_path / "s.fx", 16, 16)


def test_gathers_return_d3ds_four_texels(frame, gpu):
    """D3D's order: the lower-left, lower-right, upper-right and upper-left texel of the bilinear footprint."""
    out = run_effect(frame, PROBES / "gather.fx", device=gpu, repeat=1, warmup=0).outputs["Out"]
    src = np.arange(1, 17, dtype=float).reshape(4, 4)  # red of texel (x, y) at [y, x]

    def quad(img, x0, y0, wrap=False):
        xs = [(x0 + d) % 4 if wrap else min(max(x0 + d, 0), 3) for d in (0, 1)]
        ys = [(y0 + d) % 4 if wrap else min(max(y0 + d, 0), 3) for d in (0, 1)]
        return [img[ys[1], xs[0]], img[ys[1], xs[1]], img[ys[0], xs[1]], img[ys[0], xs[0]]]
    for x in range(4):
        assert np.allclose(out[0, x], quad(src, x, 0)), x                   # CLAMP at the right edge too
        assert np.allclose(out[2, x], quad(src, x - 1, 0)), x               # the offset
        assert np.allclose(out[3, x], quad(10 * src, x, 0)), x              # component 1: green
        assert np.allclose(out[1, x], quad(10 * src, 3, 1, wrap=True)), x   # WRAP across the edge


def test_compute_passes_storage_groupshared_and_barriers(frame, gpu):
    """ReShade 5's compute passes: threads write through a storage object, a group sums in groupshared memory
    after a barrier, a second pass reads the first's texture through its storage object, a pixel pass shows it."""
    res = run_effect(frame, PROBES / "compute.fx", device=gpu, repeat=1, warmup=0)
    grid, copy, final = res.outputs["Grid"], res.outputs["Copy"], res.outputs["final"]
    y, x = np.mgrid[0:16, 0:16]
    group_sum = np.where(x < 8, 28.0 * 8, 92.0 * 8)  # the x of a group's 64 threads, summed
    assert np.array_equal(grid[..., 0], x) and np.array_equal(grid[..., 1], y)
    assert np.array_equal(grid[..., 2], group_sum) and np.all(grid[..., 3] == 1)
    assert np.allclose(copy, grid * 0.5)
    assert np.allclose(final[:16, :16, :2], grid[..., :2], atol=0.05)  # through the half-float back buffer
    assert list(res.pass_ms) == ["pass0", "pass1", "pass2"]


def test_srgb_texture_and_srgb_write(frame, gpu):
    """An 8-bit texture written through SRGBWriteEnable holds encode(0.5) and reads 0.5 again through
    SRGBTexture; the back buffer through SRGBTexture is the frame in linear light, and written back through
    SRGBWriteEnable is the frame again. On an HDR frame (scRGB) ReShade's back buffer has no sRGB view: both
    flags change nothing there."""
    import dataclasses

    from harness.io import to_linear
    res = run_effect(frame, PROBES / "srgb.fx", device=gpu, repeat=1, warmup=0)
    out, final = res.outputs["Out"], res.outputs["final"]
    assert np.allclose(out[..., 0], 1.055 * 0.5 ** (1 / 2.4) - 0.055, atol=1 / 255)  # Vulkan's sRGB rounding
    assert np.allclose(out[..., 1], 0.5, atol=0.005)  # through the 8-bit value's own rounding
    assert np.allclose(out[..., 2], to_linear(frame.colour)[..., 0], atol=1e-3)  # tex2D
    assert np.allclose(out[..., 3], to_linear(frame.colour)[..., 1], atol=1e-3)  # tex2Dfetch
    assert np.allclose(final[..., :3], frame.colour, atol=2e-3)
    hdr = dataclasses.replace(frame, colour_encoding="linear", colour=frame.colour * 3.0)
    res = run_effect(hdr, PROBES / "srgb.fx", device=gpu, repeat=1, warmup=0)
    assert np.allclose(res.outputs["Out"][..., 2], hdr.colour[..., 0], atol=1e-2)
    assert np.allclose(res.outputs["final"][..., :3], hdr.colour, atol=1e-2)


def _one_pass(path, states: str):
    """An effect of one back-buffer pass with these extra states, on line 4 (its pass starts on line 3)."""
    path.write_text('#include "ReShade.fxh"\n'
                    "float4 PS(float4 p : SV_Position) : SV_Target { return 1; }\n"
                    "technique T { pass { VertexShader = PostProcessVS; PixelShader = PS;\n"
                    f"  {states} }} }}\n")
    return path


def test_srgb_write_with_blending_into_the_back_buffer_is_a_clear_error(tmp_path, frame, gpu):
    effect = _one_pass(tmp_path / "b.fx", "SRGBWriteEnable = true; BlendEnable = true; DestBlend = ONE;")
    with pytest.raises(FxError, match=r"b\.fx:3: pass pass0: SRGBWriteEnable with blending into the back buffer"):
        run_effect(frame, effect, device=gpu, repeat=1, warmup=0)


def test_the_stencil_buffer_masks_later_passes(frame, gpu):
    """One pass marks the left half in the stencil buffer (REPLACE where it does not discard), the next draw only
    where it EQUALs the mark, the last only where it does NOT; the buffer is cleared at every frame."""
    for frames in (1, 3):
        out = run_effect(frame, PROBES / "stencil.fx", device=gpu, frames=frames).outputs["Out"][..., 0]
        assert np.all(out[:, :16] == 1.0) and np.all(out[:, 16:] == 0.25), frames


def test_a_bad_stencil_state_is_a_clear_error(tmp_path, frame, gpu):
    effect = _one_pass(tmp_path / "s.fx", "StencilEnable = true; StencilPass = SPLAT;")
    with pytest.raises(FxError, match=r"s\.fx:4: StencilPass must be one of KEEP, ZERO, REPLACE"):
        run_effect(frame, effect, device=gpu, repeat=1, warmup=0)


def test_a_namespace_opened_with_a_qualified_name():
    """`namespace A::B { ... }` is A { B { ... } }: its names are A::B's, reached from A as B::X or A::B::X."""
    from harness.fx.namespaces import flatten
    from harness.fx.preprocess import Preprocessed
    text = ("namespace A::B { static const float X = 0.5; float F() { return X; } }\n"
            "namespace A { static const float Y = B::X + A::B::F(); }\n")
    out = flatten(Preprocessed(text, [("t.fx", 1), ("t.fx", 2), ("t.fx", 3)])).text
    assert "float A__B__X = 0.5" in out and "return A__B__X" in out
    assert "float A__Y = A__B__X + A__B__F()" in out and "namespace" not in out
