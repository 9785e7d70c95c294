"""The camera and range controls users expect from other AO effects: a horizontal field of view gives the
same view space as its vertical equivalent, and the near exclusion and the distance fade leave the pixels they
cover exactly as the game presented them, and the others as without them."""
from __future__ import annotations

import math

import numpy as np
import pytest

from conftest import REPO
from harness import run_effect
from harness.capture import load_capture

SSILVB = REPO / "shaders" / "SSILVB.fx"


def run(cap, gpu, **uniforms):
    return run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, uniforms={k: str(v) for k, v in uniforms.items()})


@pytest.mark.parametrize("mode, aspect", [(1, None), (2, 4 / 3), (3, 16 / 9)])
def test_a_horizontal_fov_is_its_vertical_equivalent(gpu, mode, aspect):
    cap = load_capture(REPO / "captures" / "demo-room")
    v = cap.camera["fov_y_degrees"]
    aspect = aspect or cap.width / cap.height
    h = math.degrees(2 * math.atan(math.tan(math.radians(v) / 2) * aspect))
    ref = run(cap, gpu).outputs
    got = run(cap, gpu, SSILVB_FovInput=mode, SSILVB_FovY=h).outputs
    for name in ("SSILVB_ViewDepthTex", "SSILVB_NormalsTex"):
        assert np.abs(got[name] - ref[name]).max() < 1e-3, name
    # A wrong reading of the same number changes the normals: the control is not a no-op.
    wrong = run(cap, gpu, SSILVB_FovInput=0, SSILVB_FovY=h).outputs["SSILVB_NormalsTex"]
    assert np.abs(wrong - ref["SSILVB_NormalsTex"]).max() > 0.05


def test_near_exclusion_and_fade_leave_their_pixels_untouched(gpu):
    cap = load_capture(REPO / "captures" / "demo-room")
    base = run(cap, gpu)
    z = base.outputs["SSILVB_ViewDepthTex"][..., 0]
    surface = np.isfinite(z) & (z < 1e4)
    near, far = np.quantile(z[surface], [0.2, 0.4])
    res = run(cap, gpu, SSILVB_NearExclude=near, SSILVB_FadeStart=far, SSILVB_FadeEnd=far * 1.2)
    final, before = res.outputs["final"][..., :3], base.outputs["final"][..., :3]
    untouched = cap.colour[..., :3]
    changed = np.abs(before - untouched).max(axis=-1) > 1e-3  # pixels the effect changes at all
    nearer = surface & (z < near - 1e-3)
    beyond = surface & (z > far * 1.2 + 1e-3)
    inside = surface & (z > near + 1e-3) & (z < far - 1e-3)
    assert (nearer & changed).sum() > 100 and (beyond & changed).sum() > 100 and (inside & changed).sum() > 100
    assert np.abs(final - untouched).max(axis=-1)[nearer | beyond].max() < 1e-3
    # In between, the pixel's own result is unchanged, up to the denoiser's reach into skipped neighbours.
    inner = inside & (np.abs(final - before).max(axis=-1) > 2e-3)
    assert inner.mean() < 0.1 * inside.mean()


def test_depth_over_image_blends_the_depth_view_in(gpu):
    cap = load_capture(REPO / "captures" / "demo-room")
    grey = run(cap, gpu, SSILVB_DebugView=1).outputs["final"][..., :3]
    over = run(cap, gpu, SSILVB_DebugView=11).outputs["final"][..., :3]
    assert np.abs(over - 0.5 * (cap.colour[..., :3] + grey)).max() < 2e-3


def test_the_metric_grid_draws_a_line_at_every_metre(gpu):
    """On a wall 5 m away (plane-facing, 60 degrees vertical FOV), the vertical lines of the grid fall where
    the wall's x crosses a whole metre; read with the wrong FOV they do not."""
    from conftest import synthetic_capture
    w, h = 160, 90
    cap, _ = synthetic_capture("plane-facing", w, h, 60.0, "reversed")
    tan_x = math.tan(math.radians(30.0)) * w / h
    x = ((np.arange(w) + 0.5) / w * 2 - 1) * tan_x * 5.0
    expected = set(np.flatnonzero(np.abs(x - np.round(x)) < 0.5 * (2 * tan_x * 5.0 / w)))
    row = h // 2 + 3  # y = -0.6 m there: no horizontal line

    def lines(**u):
        final = run(cap, gpu, SSILVB_DebugView=12, **u).outputs["final"]
        return set(np.flatnonzero(final[row, :, 0] > 0.95))

    got = lines()
    assert len(expected) >= 9
    assert all(min(abs(i - j) for j in got) <= 1 for i in expected)
    assert all(min(abs(i - j) for j in expected) <= 1 for i in got)
    wrong = lines(SSILVB_FovY=40)
    assert sum(min(abs(i - j) for j in wrong) > 1 for i in expected) >= 3
