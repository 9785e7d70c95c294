"""The Vulkan runtime on a small effect unrelated to SSILVB (tests/data/generic.fx): formats, MRT, mips,
blending, clears, back buffer chaining, uniform packing from reflection, tex2Dfetch/tex2Dsize, timings."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness import Capture, run_effect

EFFECT = Path(__file__).resolve().parent.parent / "data" / "generic.fx"
W, H = 32, 16


def capture():
    rng = np.random.default_rng(1)
    colour = rng.random((H, W, 3), dtype=np.float32)
    depth = np.tile(np.linspace(0, 1, W, dtype=np.float32), (H, 1))
    return Capture("generic", Path("<memory>"), W, H, {"fov_y_degrees": 60.0}, {}, "srgb", colour, depth)


def test_generic_effect(gpu):
    cap = capture()
    res = run_effect(cap, EFFECT, device=gpu, repeat=2, warmup=1)
    out = res.outputs
    # Pass names and timings: one row per .fx pass, in order, all positive.
    assert list(res.pass_ms) == ["Gradient", "Pair", "Accum1", "Accum2", "Show", "Half"]
    assert all(v > 0 for v in res.pass_ms.values()) and len(res.timings) == 2
    # R32F render target: x of the pixel centre.
    assert np.allclose(out["Gradient"][..., 0], np.arange(W) + 0.5)
    # MRT at half size: RG16F holds uv.x and the depth under the pixel; RGBA8 holds the packed uniforms.
    pair, raw = out["Pair"], out["Bytes"]
    assert pair.shape == (H // 2, W // 2, 2)
    assert np.allclose(pair[..., 0], (np.arange(W // 2) + 0.5) / (W // 2), atol=1e-3)
    assert np.allclose(pair[..., 1], cap.depth[::2, ::2], atol=1e-3)
    assert np.allclose(raw[0, 0], [0.25, 0.5, 0.75, 0.5], atol=1 / 255)
    # Clear then two additive passes; float2 Offset after a float3 and a float: packing from reflection.
    # Alpha keeps ReShade's default alpha blend (SrcBlendAlpha ONE, DestBlendAlpha ZERO): not accumulated.
    assert np.allclose(out["Accum"][0, 0], [0.5, 0.25, -1.0, 1.0])
    # Show (Gain 2 x colour) then Half reads the back buffer Show wrote: back to the input colour.
    assert np.allclose(out["final"][..., :3], cap.colour, atol=2e-3)


def test_mips_fetch_and_uniform_overrides(gpu):
    cap = capture()
    res = run_effect(cap, EFFECT, device=gpu, repeat=1, uniforms={"Mode": "1", "Gain": "4"})
    f = res.outputs["final"]
    # Mip 1 of the gradient averages column pairs: x = 2i + 1; tex2Dsize of mip 1 is (W/2, H/2); Half
    # halves it all. framecount is fed by the runtime: 1 on the timed run, the warm-up having been frame 0
    # (times Half: 0.5).
    expect_x = (np.arange(W) // 2) * 2 + 1.0
    assert np.allclose(f[..., 0], expect_x / 2, atol=1e-2)
    assert np.allclose(f[..., 1], W / 4) and np.allclose(f[..., 2], H / 4) and np.allclose(f[..., 3], 0.5)
    assert res.uniforms["Gain"] == [4.0] and res.uniforms["Tint"] == [0.25, 0.5, 0.75]


def test_out_of_range_and_unknown_uniforms_are_errors(gpu):
    from harness.errors import PresetError
    cap = capture()
    with pytest.raises(PresetError, match=r"Gain = 9 is outside its range \[0, 4\]"):
        run_effect(cap, EFFECT, device=gpu, uniforms={"Gain": "9"})
    with pytest.raises(PresetError, match="no uniform 'Nope'"):
        run_effect(cap, EFFECT, device=gpu, uniforms={"Nope": "1"})
    with pytest.raises(PresetError, match="not an item index"):
        run_effect(cap, EFFECT, device=gpu, uniforms={"Mode": "2"})


SOURCE_FX = """
texture ImageTex < source = "pattern.exr"; > { Width = 32; Height = 16; Format = RGBA16F; };
sampler sImageTex { Texture = ImageTex; MagFilter = POINT; MinFilter = POINT; MipFilter = POINT; };
void VS(in uint id : SV_VertexID, out float4 position : SV_Position, out float2 uv : TEXCOORD0)
{
    uv = float2(id == 2 ? 2.0 : 0.0, id == 1 ? 2.0 : 0.0);
    position = float4(uv * float2(2.0, -2.0) + float2(-1.0, 1.0), 0.0, 1.0);
}
float4 PS(float4 vpos : SV_Position, float2 uv : TEXCOORD0) : SV_Target { return tex2D(sImageTex, uv); }
technique Image { pass Show { VertexShader = VS; PixelShader = PS; } }
"""


def test_source_textures_hold_their_image(gpu, tmp_path):
    """`source = "file"` textures are loaded from the effect's folder with OpenImageIO (R, G, B in that order,
    alpha 1 where the file has none); a missing file or one of another size is an error naming the texture."""
    from harness.errors import HarnessError
    from harness.io import write_image
    fx = tmp_path / "image.fx"
    fx.write_text(SOURCE_FX)
    pattern = np.random.default_rng(2).random((H, W, 3)).astype(np.float32)
    write_image(tmp_path / "pattern.exr", pattern, "half")
    out = run_effect(capture(), fx, device=gpu, repeat=1, warmup=0).outputs["final"]
    assert np.allclose(out[..., :3], pattern, atol=1e-3) and np.allclose(out[..., 3], 1.0)
    write_image(tmp_path / "pattern.exr", pattern[:8], "half")
    with pytest.raises(HarnessError, match=r"image.fx:2.*pattern.exr is 32x8, the texture 32x16"):
        run_effect(capture(), fx, device=gpu, repeat=1, warmup=0)
    (tmp_path / "pattern.exr").unlink()
    with pytest.raises(HarnessError, match=r"source 'pattern.exr' not found"):
        run_effect(capture(), fx, device=gpu, repeat=1, warmup=0)


def test_a_frame_that_does_not_finish_is_a_clear_error(monkeypatch):
    """vkWaitForFences timing out raises VkTimeout, which is no VkError: it must still be a GpuError."""
    import vulkan as vk

    from harness.errors import GpuError
    from harness.gpu import Device

    def timeout(*a, **k):
        raise vk.VkTimeout()
    with Device("cpu") as dev:
        cmd = dev.command_buffer()
        vk.vkBeginCommandBuffer(cmd, vk.VkCommandBufferBeginInfo())
        vk.vkEndCommandBuffer(cmd)
        monkeypatch.setattr(vk, "vkWaitForFences", timeout)
        with pytest.raises(GpuError, match="did not finish the frame within 120 s"):
            dev.submit_and_wait(cmd)
        monkeypatch.undo()
        vk.vkQueueWaitIdle(dev.queue)
