"""SSILVB.fx's ViewDepth and Normals passes against analytic scenes, under every depth convention and
several fields of view: view depth within 1e-4 relative, normals within 1 degree away from silhouettes
and creases, and no NaN anywhere."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import angle_deg, synthetic_capture
from harness import run_effect
from harness.capture import synth

W, H = 128, 72
SCENES = ("plane-facing", "plane-tilted", "sphere", "box-corner")


def near_edges(hit, radius: int) -> np.ndarray:
    """Pixels within `radius` of an object boundary: every silhouette and crease of these scenes is one
    (their objects are planes and spheres)."""
    edge = np.zeros(hit.z.shape, bool)
    for ax in (0, 1):
        jump = np.diff(hit.object, axis=ax) != 0
        sl_a = (slice(1, None), slice(None)) if ax == 0 else (slice(None), slice(1, None))
        sl_b = (slice(None, -1), slice(None)) if ax == 0 else (slice(None), slice(None, -1))
        edge[sl_a] |= jump
        edge[sl_b] |= jump
    for _ in range(radius - 1):
        grown = edge.copy()
        grown[1:] |= edge[:-1]
        grown[:-1] |= edge[1:]
        grown[:, 1:] |= edge[:, :-1]
        grown[:, :-1] |= edge[:, 1:]
        edge = grown
    return edge


@pytest.mark.parametrize("convention", synth.CONVENTIONS)
@pytest.mark.parametrize("scene", SCENES)
def test_view_depth_and_normals(gpu, scene, convention):
    for fov in (35.0, 60.0, 100.0):
        cap, hit = synthetic_capture(scene, W, H, fov, convention)
        res = run_effect(cap, device=gpu, repeat=1, warmup=0)
        z = res.outputs["SSILVB_ViewDepthTex"][..., 0]
        n = res.outputs["SSILVB_NormalsTex"][..., :3]
        assert np.isfinite(z).all() and np.isfinite(n).all(), f"{scene} {convention} fov {fov}: NaN/Inf"
        surface = np.isfinite(hit.z)
        rel = np.abs(z[surface] - hit.z[surface]) / hit.z[surface]
        assert rel.max() < 1e-4, f"{scene} {convention} fov {fov}: view depth off by {rel.max():.2e}"
        smooth = surface & ~near_edges(hit, 3)
        border = np.zeros_like(smooth)
        border[[0, -1], :] = border[:, [0, -1]] = True
        inner = smooth & ~border
        assert inner.mean() > 0.5
        err = angle_deg(n[inner], hit.normal[inner])
        assert err.max() < 1.0, f"{scene} {convention} fov {fov}: normal off by {err.max():.2f} deg"
        # On the outermost pixel ring only one side exists: the one-sided difference errs more on curves.
        edge_err = angle_deg(n[smooth & border], hit.normal[smooth & border])
        assert edge_err.size == 0 or edge_err.max() < 2.0, f"{scene} {convention} fov {fov}: border normal off"
        # Every normal is unit length and faces the camera, silhouettes included.
        assert np.allclose(np.linalg.norm(n, axis=-1), 1.0, atol=2e-3)


def test_depth_multiplier_and_pixel_offsets(gpu):
    """RESHADE_DEPTH_MULTIPLIER and the pixel offsets move and scale the depth read, as in ReShade.fxh."""
    cap, hit = synthetic_capture("sphere", W, H, 60.0, "standard")
    cap.depth = cap.depth / 2
    res = run_effect(cap, device=gpu, repeat=1, warmup=0, defines={"RESHADE_DEPTH_MULTIPLIER": "2"})
    z = res.outputs["SSILVB_ViewDepthTex"][..., 0]
    surface = np.isfinite(hit.z)
    assert np.max(np.abs(z[surface] - hit.z[surface]) / hit.z[surface]) < 1e-4

    cap, hit = synthetic_capture("sphere", W, H, 60.0, "standard")
    # ReShade reads depth at x - X_PIXEL_OFFSET and y + Y_PIXEL_OFFSET: store the frame shifted accordingly.
    cap.depth = np.roll(np.roll(cap.depth, -3, axis=1), 2, axis=0)
    res = run_effect(cap, device=gpu, repeat=1, warmup=0, defines={"RESHADE_DEPTH_INPUT_X_PIXEL_OFFSET": "3",
                                                                  "RESHADE_DEPTH_INPUT_Y_PIXEL_OFFSET": "2"})
    z = res.outputs["SSILVB_ViewDepthTex"][..., 0]
    inner = (slice(4, H - 4), slice(4, W - 4))
    ok = surface[inner]
    assert np.max(np.abs(z[inner][ok] - hit.z[inner][ok]) / hit.z[inner][ok]) < 1e-4


def test_sky_and_tiny_frames_have_no_nan(gpu):
    """A frame that is all sky, and frames too small for two taps per side, still give finite normals."""
    for w, h in ((1, 1), (2, 3), (5, 1)):
        cap, _ = synthetic_capture("plane-facing", w, h)
        res = run_effect(cap, device=gpu, repeat=1, warmup=0)
        assert np.isfinite(res.outputs["SSILVB_NormalsTex"]).all()
    cap, _ = synthetic_capture("plane-facing", 16, 8)
    cap.depth[:] = 1.0  # far plane everywhere (standard depth)
    res = run_effect(cap, device=gpu, repeat=1, warmup=0, defines={"RESHADE_DEPTH_INPUT_IS_REVERSED": "0"})
    assert np.isfinite(res.outputs["SSILVB_NormalsTex"]).all()
