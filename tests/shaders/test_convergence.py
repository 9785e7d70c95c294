"""AO that converges: on every bundled test-size capture, AO error against the path-traced reference does not
rise from one quality preset to the next, nor from Ultra to the bench's `dense` (16 slices x 32 steps; ties
within 0.001), so that more samples never make the picture worse. pole and columns, thin objects in front of a
wall, broke it until each sample's thickness came from its surface's extent across the screen (README,
"Thickness from the surface's extent"), and columns rose from Ultra to dense until the share of a sector that
takes it grew with the steps (SSILVB_SectorCover; README, "Sector rounding")."""
from __future__ import annotations

import numpy as np
import pytest

from harness.bench.configs import builtin
from harness.capture import find_captures, load_capture
from harness.metrics import ao_errors
from harness.run import REPO, run_effect

QUALITIES = ["low", "medium", "high", "ultra", "dense"]  # the bench's configurations, in order
TIE = 0.001


def _ao_errors(cap, gpu) -> list[float]:
    out = []
    for q in QUALITIES:
        res = run_effect(cap, uniforms=builtin()[q].uniforms, device=gpu, repeat=1, warmup=0)
        out.append(ao_errors(res.result("ao"), cap.references["ao"])["ao_mae"])
    return out


@pytest.mark.parametrize("folder", [f for f in find_captures(REPO / "captures") if f.parent.name == "captures"],
                         ids=lambda f: f.name)
def test_ao_error_does_not_rise_with_quality(folder, gpu):
    cap = load_capture(folder)
    err = _ao_errors(cap, gpu)
    rises = [i for i in range(len(err) - 1) if err[i + 1] > err[i] + TIE]
    assert not rises, f"{cap.name}: AO MAE low..dense {[round(e, 4) for e in err]}"


def test_continuity_taken_apart_by_direction(gpu):
    """_SSILVB_CONTINUITY_RECEDING (1 by default: the same slope both ways, which tests/test_isa.py's VALU bounds
    keep free): samples farther than the one before them join at their own slope. At continuity 4 with farther
    samples at half of it, a solid box's corner darkens as with continuity 4 both ways (AO closer to the reference
    than the default's), and the thin pole is no longer joined to the wall behind it as it is then (README, "The
    bitmask, and the choices made"). Measured without the wide surfaces' steeper joins (_SSILVB_CONTINUITY_WIDE 1),
    which give the box corner what continuity 4 gives it."""
    def ao(name, defines=None, uniforms=None):
        cap = load_capture(REPO / "captures" / name)
        res = run_effect(cap, defines={"_SSILVB_CONTINUITY_WIDE": "1", **(defines or {})}, uniforms=uniforms,
                         device=gpu, repeat=1, warmup=0)
        return ao_errors(res.result("ao"), cap.references["ao"])["ao_mae"]

    asym = ({"_SSILVB_CONTINUITY_RECEDING": "0.5"}, {"SSILVB_Continuity": "4"})
    box_default, box_asym = ao("box-corner"), ao("box-corner", *asym)
    box_4 = ao("box-corner", uniforms={"SSILVB_Continuity": "4"})
    assert box_asym < box_default - 0.001 and abs(box_asym - box_4) < 0.0005, (box_default, box_asym, box_4)
    pole_default, pole_asym = ao("pole"), ao("pole", *asym)
    pole_4 = ao("pole", uniforms={"SSILVB_Continuity": "4"})
    assert pole_asym < 0.6 * pole_4 and pole_asym < pole_default + 0.0005, (pole_default, pole_asym, pole_4)


def test_wide_surfaces_join_at_a_steeper_slope(gpu):
    """_SSILVB_CONTINUITY_WIDE (1.5 by default): a sample nearer than the one before it joins at 1.5 times the
    continuity's slope where the thickness estimate found its surface wider than the cap. The solid box's corner
    darkens towards the reference (AO alone at Medium, 320 x 180: measured 0.0241 -> 0.0219), nearly as far as
    continuity 6 for every sample takes it (0.0216); the thin pole, which continuity 6 joins to the wall behind it
    (measured 0.0022 -> 0.0138), stays apart (0.0023) (README, "Joins of wide surfaces")."""
    def ao(name, defines=None, uniforms=None):
        cap = load_capture(REPO / "captures" / name)
        res = run_effect(cap, defines={"SSILVB_FEATURES": "0", **(defines or {})},
                         uniforms={"SSILVB_Quality": "1", **(uniforms or {})}, device=gpu, repeat=1, warmup=0)
        return ao_errors(res.result("ao"), cap.references["ao"])["ao_mae"]

    slope_alone = {"_SSILVB_CONTINUITY_WIDE": "1"}
    box_default, box_alone = ao("box-corner"), ao("box-corner", slope_alone)
    box_6 = ao("box-corner", slope_alone, {"SSILVB_Continuity": "6"})
    assert box_default < box_alone - 0.0015 and box_default < box_6 + 0.0005, (box_default, box_alone, box_6)
    pole_default, pole_alone = ao("pole"), ao("pole", slope_alone)
    pole_6 = ao("pole", slope_alone, {"SSILVB_Continuity": "6"})
    assert pole_default < pole_alone + 0.0005 and pole_default < 0.3 * pole_6, (pole_default, pole_alone, pole_6)


def test_sector_cover_grows_with_the_steps(gpu):
    """The share of a sector that takes it (SSILVB_SectorCover): a twentieth up to Ultra's 12 steps per side, so
    the presets are what the fixed 0.05 gives; rising linearly to 0.5 at 32 (0.275 at 22), which at 32 steps takes
    fewer sectors than 0.05 would (AO brighter on the thin columns, closer to the reference)."""
    cap = load_capture(REPO / "captures" / "columns")

    def ao(steps, cover=None):
        uniforms = {"SSILVB_Quality": "4", "SSILVB_CustomSlices": "4", "SSILVB_CustomSteps": str(steps),
                    "SSILVB_CustomFarSteps": "4"}
        defines = {"_SSILVB_SECTOR_COVER": cover} if cover else None
        return run_effect(cap, defines=defines, uniforms=uniforms, device=gpu, repeat=1, warmup=0).result("ao")

    assert np.array_equal(ao(12), ao(12, "0.05"))
    dense, fixed = ao(32), ao(32, "0.05")
    assert np.array_equal(dense, ao(32, "0.5")) and np.array_equal(ao(22), ao(22, "0.275"))
    ref = cap.references["ao"]
    err = ao_errors(dense, ref)["ao_mae"], ao_errors(fixed, ref)["ao_mae"]
    assert dense.mean() > fixed.mean() + 0.002 and err[0] < err[1] - 0.002, err


def test_radius_clip_closes_the_gap_where_the_radius_ends(gpu):
    """_SSILVB_RADIUS_CLIP (an experiment for AO alone, off by default): the first sample beyond the search sphere,
    after one inside it that occluded, occludes the surface between them up to the sphere (1), or half the way to
    itself (2, the cheap form). At Medium's 6 steps the foot of `fence`'s wall (the floor in front of it) and
    `emissive-patch`'s room come closer to the reference (measured at 320 x 180: AO MAE 0.0238 -> 0.0208 with 1 and
    0.0209 with 2, 0.0172 -> 0.0120 and 0.0129; README, "Where the radius ends between samples")."""
    medium = builtin()["ao-medium"].uniforms
    for name, gains in (("fence", (0.08, 0.08)), ("emissive-patch", (0.25, 0.2))):
        cap = load_capture(REPO / "captures" / name)
        errs = []
        for clip in ("0", "1", "2"):
            res = run_effect(cap, defines={"SSILVB_FEATURES": "0", "_SSILVB_RADIUS_CLIP": clip}, uniforms=medium,
                             device=gpu, repeat=1, warmup=0)
            errs.append(ao_errors(res.result("ao"), cap.references["ao"])["ao_mae"])
        for err, gain in zip(errs[1:], gains, strict=True):
            assert err < (1.0 - gain) * errs[0], (name, errs)


def test_radius_clip_helps_the_horizons_alike(gpu):
    """The same clip given to the GTAO baseline (`gtao-<q>-radius-clip`) lowers its error where the bitmask's does,
    so that ratios with the clip compare representations (measured at 320 x 180, Medium: `fence` 0.0330 -> 0.0309,
    `emissive-patch` 0.0164 -> 0.0114; README, "Where the radius ends between samples")."""
    cfgs = builtin()
    for name, gain in (("fence", 0.04), ("emissive-patch", 0.25)):
        cap = load_capture(REPO / "captures" / name)
        errs = []
        for cfg in (cfgs["gtao-medium"], cfgs["gtao-medium-radius-clip"]):
            res = run_effect(cap, cfg.effect, None, cfg.defines, cfg.uniforms, device=gpu, repeat=1, warmup=0)
            errs.append(ao_errors(res.result("ao"), cap.references["ao"])["ao_mae"])
        assert errs[1] < (1.0 - gain) * errs[0], (name, errs)
