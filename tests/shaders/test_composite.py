"""The compositing model of SSILVB/Composite.fxh: fed with a capture's own references (the ambient share the
game presented, the true visibility of that ambient light, the albedo, the indirect light) instead of the slice
pass's estimates, the same compositing code reproduces the reference frame on every bundled capture: the
formula is proven before its estimators are judged."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from conftest import REPO
from harness import run_effect
from harness.capture import find_captures, load_capture
from harness.io import to_linear, to_srgb, write_image
from harness.metrics import flip

ORACLE = REPO / "tests" / "data" / "composite_oracle.fx"
CAPTURES = [load_capture(f) for f in find_captures(REPO / "captures")]
# HDR-FLIP of the oracle composite against the reference frame: the references are stored with 8 bits of
# mantissa and as half floats, which alone leaves this much (measured 0.0030 to 0.0083 over the 17 bundled
# test-size captures; the untouched frames are at 0.0058 to 0.42).
FLIP_FLOOR = 0.01


def oracle_inputs(cap, folder):
    ref = cap.references
    surface = ref["albedo"][..., :1] >= 0
    share = np.where(surface, ref["presented_ambient"], 0.0)
    # Visibility of the presented ambient light: what the truth keeps of it (albedo x ambient x sky visibility)
    # over what the game presented (1 where the game presented none).
    vis = np.where(share > 1e-6, np.where(surface, ref["ambient"], 0.0) / np.maximum(share, 1e-6), 1.0)
    for name, data in (("share", share), ("visibility", vis), ("albedo", np.where(surface, ref["albedo"], 0.0)),
                       ("indirect", np.where(surface, ref["indirect"], 0.0))):
        write_image(folder / f"oracle_{name}.exr", data.astype(np.float32))


@pytest.mark.parametrize("cap", CAPTURES, ids=[c.name for c in CAPTURES])
def test_the_composite_reproduces_the_reference_frame(gpu, tmp_path, cap):
    shutil.copy(ORACLE, tmp_path / ORACLE.name)
    oracle_inputs(cap, tmp_path)
    res = run_effect(cap, tmp_path / ORACLE.name, device=gpu, repeat=1, warmup=0, include_dirs=[REPO / "shaders"])
    out = res.outputs["final"][..., :3]
    out = to_linear(out) if cap.colour_encoding == "srgb" else out
    ref = cap.references["final"]
    if cap.colour_encoding == "srgb":  # an SDR back buffer holds [0, 1]: the reference as it can show it
        ref = np.clip(ref, 0.0, 1.0)
    err = flip(ref, out)
    untouched = flip(ref, to_linear(cap.colour) if cap.colour_encoding == "srgb" else cap.colour)
    print(f"{cap.name}: FLIP {err:.4f} (untouched frame {untouched:.4f})")
    assert err <= FLIP_FLOOR, f"{cap.name}: FLIP {err:.4f} against the reference frame"
    assert err < untouched


def _view(gpu, cap, view, **uniforms):
    """A debug view of the accurate composite's estimates, in linear light."""
    res = run_effect(cap, device=gpu, repeat=1, warmup=0, uniforms={"SSILVB_DebugView": str(view), **uniforms})
    return to_linear(res.outputs["final"][..., :3])


def _luminance(c):
    return c @ np.array([0.2126, 0.7152, 0.0722], np.float32)


def test_the_ambient_level_is_read_from_the_darkest_surfaces(gpu):
    """A frame with no sky whose surfaces are grey at luminance 0.5 except 2 % of its pixels at 0.05 (the
    ambient-lit ones): the ambient level is the darkest surfaces' 0.5 % percentile, found in the octave 2^-5 to
    2^-4 and then within its eighth around 0.05 (2^-5 2^(5/8) = 0.048 to 2^-5 2^(6/8) = 0.053), so the dark pixels
    are (nearly) all ambient share and the bright ones a tenth of it."""
    from conftest import synthetic_capture
    cap, hit = synthetic_capture("plane-facing", 128, 72, 60.0, "reversed")
    assert np.isfinite(hit.z).all()  # no sky
    lin = np.full(cap.colour.shape, 0.5, np.float32)
    dark = np.zeros(cap.colour.shape[:2], bool)
    dark[::10, ::5] = True  # 2 % of the pixels, spread over the frame
    lin[dark] = 0.05
    cap.colour = to_srgb(lin)
    share = _luminance(_view(gpu, cap, 9))
    level = share[~dark].mean()  # share = C min(1, a / lum C): a itself at the bright pixels
    assert 2 ** (-5 + 5 / 8) - 1e-4 <= level <= 2 ** (-5 + 6 / 8) + 1e-4, level
    assert np.allclose(share[dark], min(level, 0.05), rtol=0.01)
    # A fixed ambient level overrides the frame's: level 0.2 makes the bright pixels 40 % ambient.
    fixed = _luminance(_view(gpu, cap, 9, SSILVB_AmbientLevelSource="3", SSILVB_AmbientLevel="0.2"))
    assert np.allclose(fixed[~dark], 0.2, rtol=0.02)


def test_black_shadows_have_no_ambient_share_and_the_typical_albedo(gpu):
    """Sunlit surfaces and black shadows under a bright sky box (a game with no ambient term): the darkest
    surfaces are black, so nothing is ambient share (the composite darkens nothing), and the black pixels take
    the typical albedo for the light they receive."""
    from conftest import synthetic_capture
    cap, hit = synthetic_capture("demo-room", 128, 72, 60.0, "reversed")
    surface = np.isfinite(hit.z)
    assert 0.05 < (~surface).mean() < 0.9  # there is sky
    lin = to_linear(cap.colour)
    shadow = surface & (np.arange(128)[None, :] < 40)
    lin[shadow] = 0.0
    cap.colour = to_srgb(lin)
    assert _view(gpu, cap, 9)[surface].max() < 1e-3
    albedo = _view(gpu, cap, 10, SSILVB_Albedo="0.4")
    assert np.allclose(albedo[shadow], 0.4, atol=0.01)
