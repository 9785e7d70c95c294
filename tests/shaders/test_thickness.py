"""The thickness estimate (_SSILVB_THICKNESS_MODEL 2, SSILVB/Thickness.fxh) on analytic scenes: a sample is as thick
as its surface is wide across the screen, where that is less than the growing model's max(Thickness, 0.1 z). A
pole 0.12 wide and deep is taken as about that thick, the wall behind it and open planes as the cap; and AO then
stops over-occluding the wall behind the pole, where the growing model darkens it (README, "Thickness from the
surface's extent"). A surface wider than the cap is stored with a negative thickness, the mark that lets the slice pass
join its samples at a steeper slope (_SSILVB_CONTINUITY_WIDE)."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import REPO, synthetic_capture
from harness import run_effect
from harness.bench.configs import builtin
from harness.capture import synth

SSILVB = REPO / "shaders" / "SSILVB.fx"
EXTENT = {"_SSILVB_THICKNESS_MODEL": "2"}
GROWING = {"_SSILVB_THICKNESS_MODEL": "1"}


def _thickness(res) -> tuple[np.ndarray, np.ndarray]:
    """View z and thickness as the slice pass reads them."""
    tex = res.outputs["SSILVB_DepthThicknessTex"]
    return tex[..., 0], tex[..., 1]


def _cap(z: np.ndarray) -> np.ndarray:
    return np.maximum(0.25, 0.1 * z)  # SSILVB_Thickness's default, _SSILVB_THICKNESS_GROWTH


def test_a_thin_pole_is_as_thick_as_it_is_wide(gpu):
    """Pole 0.12 x 0.12 at z = 5, wall at z = 6, 320 x 180 (the pole about 4 pixels wide): on the pole the estimate
    lies within a factor 1.5 of its width (measured 0.134; the cap is 0.5), positive: narrower than the cap; on the wall
    away from the pole it is the cap exactly, marked as wider than it (negative)."""
    cap, hit = synthetic_capture("pole", 320, 180, 60.0, "reversed")
    res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "0", **EXTENT})
    z, t = _thickness(res)
    ys, xs = np.mgrid[0:180, 0:320]
    inner = (ys > 10) & (ys < 170)
    pole = (hit.object == 1) & inner
    assert pole.sum() > 300
    assert t[pole].min() > 0.0
    assert 0.08 <= np.median(t[pole]) <= 0.18 and t[pole].max() < 0.5, (np.median(t[pole]), t[pole].max())
    # the pole's edge pixels say the same: no rim of thinner or thicker taps
    assert np.percentile(t[pole], 5) >= 0.06 and np.percentile(t[pole], 95) <= 0.2
    wall = (hit.object == 0) & inner & (np.abs(xs - 160) > 12)
    np.testing.assert_allclose(-t[wall], _cap(z[wall]), rtol=1e-5)


@pytest.mark.parametrize("scene", ["plane-facing", "plane-tilted", "plane-open"])
def test_open_surfaces_keep_the_cap(gpu, scene):
    """On a plane, facing, tilted or running to the horizon, depth never falls away but at the horizon: every
    pixel keeps the growing model's thickness, so model 2 changes nothing there, and is marked as wider than it."""
    far = 100.0
    cap, hit = synthetic_capture(scene, 160, 90, 60.0, "reversed", far=far)
    res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "0", **EXTENT})
    z, t = _thickness(res)
    surface = np.isfinite(hit.z)
    np.testing.assert_allclose(np.abs(t[surface]), _cap(z[surface]), rtol=1e-5)
    # marked wide but where the effect reads sky (plane-open's horizon, at the far plane: its cap, unmarked)
    assert np.all(t[surface & (z < 0.99 * far)] < 0.0)


def test_the_wall_behind_a_thin_pole_is_not_over_occluded(gpu):
    """At Ultra, where more samples land on the pole, the growing model takes the pole as 0.5 thick and darkens the
    wall behind it; with the estimate the wall's AO error within 20 pixels of the pole is at most half the growing
    model's (the ray-cast reference of tests/shaders/test_lighting.py)."""
    from test_lighting import reference_ao
    w, h = 128, 72
    cap, hit = synthetic_capture("pole", w, h, 60.0, "reversed")
    ys, xs, ref = reference_ao("pole", hit, step=2)
    near_pole = (hit.object[ys, xs] == 0) & (np.abs(xs - w / 2) < 20)
    err = {}
    for name, defines in (("growing", GROWING), ("extent", EXTENT)):
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "0", **defines},
                         uniforms={"SSILVB_Quality": "3"})
        err[name] = np.abs(res.result("ao")[ys, xs] - ref)[near_pole].mean()
    assert err["extent"] < 0.5 * err["growing"], err


def test_a_board_seen_face_on_is_as_thin_as_its_side_shows(gpu):
    """A board 3 cm thick, 1.2 m wide and 0.5 m deep, 0.5 m above a floor and seen from above (captures/scenes/
    board.json, 320 x 180): its top is wider than the cap, so its extent says the cap (0.32 there, about 3 times the
    0.03 m the view ray crosses inside it, 0.03 / |V.n|). Where its top ends in a fall and its front edge would show
    on screen if it were thick, the side-face bound (_SSILVB_THICKNESS_SIDES) takes it within a factor 1.6 of that
    (measured 1.31), still marked as wide; the solid box beside it, whose front face shows, keeps the cap, which it
    loses at its far end where walks at a slant to the side's motion count too (_SSILVB_SIDE_ALIGN 0)."""
    cap, hit = synthetic_capture("board", 320, 180, 60.0, "reversed")
    P = np.where(np.isfinite(hit.position), hit.position, 0.0)
    V = P / np.maximum(np.linalg.norm(P, axis=-1, keepdims=True), 1e-9)  # sky: 0, unused
    crossed = 0.03 / np.abs(np.sum(V * hit.normal, axis=-1)).clip(1e-3)  # the view ray's path inside the board
    top = (hit.object == 1) & (hit.normal[..., 1] > 0.9)
    box_top = (hit.object == 2) & (hit.normal[..., 1] > 0.9)
    assert top.sum() > 300 and box_top.sum() > 300
    ratio = {}
    for sides in ("1", "0"):
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0,
                         defines={"SSILVB_FEATURES": "0", **EXTENT, "_SSILVB_THICKNESS_SIDES": sides})
        z, t = _thickness(res)
        ratio[sides] = np.abs(t[top]) / crossed[top]
        np.testing.assert_allclose(-t[box_top], _cap(z[box_top]), rtol=1e-5)
        assert np.mean(t[top] < 0.0) > 0.9  # wide: its samples keep the wide joins
    assert 0.8 <= np.median(ratio["1"]) <= 1.6 and np.percentile(ratio["1"], 90) <= 2.0, np.percentile(ratio["1"],
                                                                                                    [10, 50, 90])
    assert np.median(ratio["0"]) >= 2.5  # the extent alone: the cap
    # Without the walks' alignment with the side's motion on screen, diagonal walks across the box's far end, whose
    # side turns away, bound it too (measured 14 of its 407 top pixels below the cap)
    res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0,
                     defines={"SSILVB_FEATURES": "0", **EXTENT, "_SSILVB_THICKNESS_SIDES": "1",
                              "_SSILVB_SIDE_ALIGN": "0.0"})
    z, t = _thickness(res)
    assert np.sum(np.abs(t[box_top]) < 0.99 * _cap(z[box_top])) >= 5


def test_the_floor_beside_a_board_converges_with_the_footprint(gpu):
    """The floor around the board of the test above (within 0.2 m of its footprint), AO alone against the ray-cast
    reference within the effect's 1.5 m radius (0.74 there): the default takes the board as thick as the cap and
    darkens the floor the more samples land on the board (AO MAE there measured 0.039 at Ultra, 0.069 at the bench's
    dense, 16 x 32); with the side-face bound it converges (0.042, 0.024), but only with the footprint: a board's
    sample under sparse steps standing for the surface between it and the previous sample (_SSILVB_SIDE_FOOTPRINT;
    the bound alone misses the board at Ultra, 0.121). README, "Boards seen face-on"."""
    cap, hit = synthetic_capture("board", 320, 180, 60.0, "reversed")
    board = synth.SCENES["board"]()[1]
    ys, xs = np.mgrid[2:178:2, 2:318:2]
    P = hit.position[ys, xs]
    near = ((hit.object[ys, xs] == 0) & (P[..., 0] > board.lo[0] - 0.2) & (P[..., 0] < board.hi[0] + 0.2) &
            (P[..., 2] > board.lo[2] - 0.2) & (P[..., 2] < board.hi[2] + 0.2))
    ys, xs = ys[near], xs[near]
    assert ys.size > 200
    ref = synth.ambient_occlusion(synth.SCENES["board"](), hit.position[ys, xs], hit.normal[ys, xs], 1.5)
    configs = builtin()

    def err(quality, **defines):
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, uniforms=configs[quality].uniforms,
                         defines={"SSILVB_FEATURES": "0", **EXTENT, **defines})
        return float(np.abs(res.result("ao")[ys, xs] - ref).mean())

    sides = {"_SSILVB_THICKNESS_SIDES": "1"}
    default = err("ultra"), err("dense")
    option = err("ultra", **sides), err("dense", **sides)
    bound_alone = err("ultra", **sides, _SSILVB_SIDE_FOOTPRINT="0")
    assert default[1] > default[0] + 0.01, default  # the default over-darkens with more samples
    assert option[1] <= option[0] + 0.001 and option[1] < 0.5 * default[1], (option, default)
    assert option[0] < 1.2 * default[0] and option[0] < 0.5 * bound_alone, (option, default, bound_alone)
