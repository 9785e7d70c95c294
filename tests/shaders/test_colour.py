"""shaders/SSILVB/Color.fxh and Host.fxh on their own (tests/data/colour.fx): every back-buffer colour space
ReShade reports decodes to linear BT.709 light on scRGB's scale and encodes back, and the host is detected
from ReShade's version, not from BUFFER_COLOR_BIT_DEPTH alone."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from harness import Capture, run_effect

EFFECT = Path(__file__).resolve().parent.parent / "data" / "colour.fx"
SHADERS = [Path(__file__).resolve().parent.parent.parent / "shaders"]  # its include search path, as a user sets one


def frame(signal: np.ndarray) -> Capture:
    """A back buffer holding these values as they are (float16, as the harness uploads a linear capture)."""
    h, w, _ = signal.shape
    depth = np.ones((h, w), np.float32)
    return Capture("colour", Path("<memory>"), w, h, {"fov_y_degrees": 60.0}, {}, "linear",
                   signal.astype(np.float32), depth)


def signals() -> np.ndarray:
    """Greys from black to white and saturated BT.2020 colours, 16 x 8."""
    g = np.linspace(0.0, 1.0, 64, dtype=np.float32)
    rng = np.random.default_rng(7)
    c = rng.random((64, 3), dtype=np.float32) ** 0.5
    return np.concatenate([np.repeat(g[:, None], 3, axis=1), c]).reshape(8, 16, 3)


def run(signal: np.ndarray, space: int, **kw):
    return run_effect(frame(signal), EFFECT, repeat=1, warmup=0, defines={"BUFFER_COLOR_SPACE": str(space)},
                      include_dirs=SHADERS, **kw)


@pytest.mark.parametrize("space", [1, 2, 3, 4])
def test_every_colour_space_round_trips(gpu, space):
    s = signals().astype(np.float16).astype(np.float32)
    res = run(s, space, device=gpu)
    assert res.outputs["Macros"][0, 0, 1] == space
    out = res.outputs["final"][..., :3]
    assert np.abs(out - s).max() < 1e-3, f"BUFFER_COLOR_SPACE {space}: {np.abs(out - s).max()}"


def test_hdr10_and_hlg_decode_known_colours(gpu):
    """Greys keep their chromaticity through the primaries' change (both share D65). PQ: a signal of 0.5 is
    92.25 cd/m2 (SMPTE ST 2084), so 92.25 / 80 on scRGB's scale; HLG: 0.5 is scene light 1/12 (BT.2100),
    and scene light 1 is 1000 cd/m2, so 1000 / 12 / 80."""
    grey = np.full((2, 2, 3), 0.5, np.float32)
    pq = run(grey, 3, device=gpu).outputs["Decoded"][..., :3]
    assert np.allclose(pq, 92.2457 / 80.0, rtol=1e-3), pq[0, 0]
    hlg = run(grey, 4, device=gpu).outputs["Decoded"][..., :3]
    assert np.allclose(hlg, 1000.0 / 12.0 / 80.0, rtol=1e-3), hlg[0, 0]
    # A pure BT.2020 red is outside BT.709: negative green and blue in linear BT.709, red above the grey's.
    red = np.zeros((2, 2, 3), np.float32)
    red[..., 0] = 0.5
    lin = run(red, 3, device=gpu).outputs["Decoded"][0, 0, :3]
    assert lin[0] > 92.2457 / 80.0 and lin[1] < 0.0 and lin[2] < 0.0


@pytest.mark.parametrize("reshade, bit_depth, modern", [(60000, 8, 1), (50000, 8, 1), (40901, 8, 0), (40400, 8, 0),
                                                        (60000, None, 0)])
def test_host_is_detected_from_the_reshade_version(gpu, reshade, bit_depth, modern):
    """countbits arrived in ReShade 5.0; ReShade 4.4-4.9 define BUFFER_COLOR_BIT_DEPTH without it, vkBasalt's
    compiler neither. The shim and countbits agree."""
    res = run_effect(frame(signals()), EFFECT, repeat=1, warmup=0, device=gpu, include_dirs=SHADERS,
                     modern_host=bit_depth is not None,
                     defines={"__RESHADE__": str(reshade)})
    assert res.outputs["Macros"][0, 0, 0] == modern
    assert res.outputs["Macros"][0, 0, 2] == 8
