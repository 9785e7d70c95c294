"""The slice pass, denoiser and composite of SSILVB.fx, and the GTAO/HBIL baselines, on analytic scenes whose
answers are known: open planes, a right-angle groove and a thin pole against a ray-cast reference AO, the
normalisation of indirect light, energy bounds, skips, feature toggles and both host paths."""
from __future__ import annotations

import itertools

import numpy as np
import pytest

from conftest import REPO, synthetic_capture
from harness import run_effect
from harness.capture import load_capture, synth
from harness.io import to_linear, to_srgb

W, H = 128, 72
SSILVB = REPO / "shaders" / "SSILVB.fx"
GTAO = REPO / "shaders" / "baselines" / "GTAO.fx"
HBIL = REPO / "shaders" / "baselines" / "HBIL.fx"


def reference_ao(scene, hit, radius=1.5, step=3, min_z=0.0):
    """Ray-cast cosine-weighted AO within `radius` at every `step`-th pixel (256 stratified rays each)."""
    ys, xs = np.mgrid[2:H - 2:step, 2:W - 2:step]
    keep = np.isfinite(hit.z[ys, xs]) & (hit.z[ys, xs] > min_z)
    ys, xs = ys[keep], xs[keep]
    ref = synth.ambient_occlusion(synth.SCENES[scene](), hit.position[ys, xs], hit.normal[ys, xs], radius)
    return ys, xs, ref


def ao_of(res):
    return res.result("ao")  # where the effect declares it: SSILVB_DenoisedTex.a, SSILVB_GTAO_DenoisedTex.a, ...


@pytest.mark.parametrize("effect, defines", [
    (SSILVB, {}), (SSILVB, {"_SSILVB_THICKNESS_MODEL": "0"}), (SSILVB, {"_SSILVB_THICKNESS_MODEL": "1"}),
    (SSILVB, {"SSILVB_DEPTH_MIPS": "1"}), (GTAO, {}), (HBIL, {}),
], ids=["default", "thickness-constant", "thickness-growing", "mips-1", "gtao", "hbil"])
def test_open_planes_are_unoccluded(gpu, effect, defines):
    """A plane under open sky has AO = 1 (within 0.01) away from the frame border, facing or tilted."""
    for scene in ("plane-facing", "plane-open"):
        cap, hit = synthetic_capture(scene, W, H, 60.0, "reversed")
        res = run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines=defines,
                         uniforms={"SSILVB_Quality": "3"})
        ao = ao_of(res)[2:-2, 2:-2]
        surface = np.isfinite(hit.z)[2:-2, 2:-2]
        assert ao[surface].min() >= 0.99, f"{scene}: AO {ao[surface].min():.4f}"
        gi = res.result("indirect")  # None for GTAO, which computes none
        assert gi is None or np.abs(gi).max() < 1e-3  # nothing on screen to bounce from


def test_groove_matches_ray_cast_reference(gpu):
    """A right-angle groove (floor and wall), thick occluders: AO within 0.035 mean absolute error of a
    ray-cast cosine-weighted reference at High quality; the bitmask with a thickness beyond the scene's
    depth equals the GTAO horizons (the same integral, two representations)."""
    cap, hit = synthetic_capture("groove", W, H, 60.0, "reversed")
    ys, xs, ref = reference_ao("groove", hit, min_z=2.5)
    aos = {}
    for name, effect, u in (("ssilvb", SSILVB, {"SSILVB_Thickness": "10"}), ("gtao", GTAO, {})):
        res = run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "0"},
                         uniforms={"SSILVB_Quality": "2", **u})
        aos[name] = ao_of(res)[ys, xs]
        mae = np.abs(aos[name] - ref).mean()
        assert mae < 0.035, f"{name}: MAE {mae:.4f} against the reference"
    assert np.abs(aos["ssilvb"] - aos["gtao"]).mean() < 0.005


def test_thin_pole_lets_light_pass_where_gtao_draws_a_halo(gpu):
    """A 0.12-wide pole 1 unit in front of a wall: GTAO (infinite thickness) over-occludes the wall around
    the pole; SSILVB's AO error there is at most 0.3x GTAO's (measured 0.15x at 160x90)."""
    cap, hit = synthetic_capture("pole", W, H, 60.0, "reversed")
    ys, xs, ref = reference_ao("pole", hit, step=2)
    wall = hit.object[ys, xs] == 0
    near_pole = wall & (np.abs(xs - W / 2) < 20)
    err = {}
    for name, effect in (("ssilvb", SSILVB), ("gtao", GTAO)):
        res = run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "0"},
                         uniforms={"SSILVB_Quality": "2"})
        ao = ao_of(res)[ys, xs]
        err[name] = np.abs(ao - ref)[near_pole].mean()
        if name == "gtao":
            assert (ao - ref)[near_pole].mean() < -0.01, "GTAO's halo should be there"
    assert err["ssilvb"] < 0.3 * err["gtao"], err


def test_continuity_closes_the_gaps_of_sparse_samples(gpu):
    """With the default thickness and Medium's sparse steps, a wall rising from the floor changes depth by
    more than the thickness between samples: joining samples no steeper than the continuity slope occludes
    those gaps. In the groove the AO error drops by at least 15 % (measured 20 % at 128x72) against joining
    by thickness alone, and the bias (AO too bright) shrinks; on the pole light still passes (tested above,
    with the default continuity)."""
    cap, hit = synthetic_capture("groove", W, H, 60.0, "reversed")
    ys, xs, ref = reference_ao("groove", hit, min_z=2.5)
    err, bias = {}, {}
    for c in ("0", "3"):
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "0"},
                         uniforms={"SSILVB_Quality": "1", "SSILVB_Continuity": c})
        d = ao_of(res)[ys, xs] - ref
        err[c], bias[c] = np.abs(d).mean(), d.mean()
    assert err["3"] < 0.85 * err["0"], err
    assert 0 < bias["3"] < bias["0"], bias


def uniform_capture(scene, value=0.5):
    """A scene whose every surface presents the same linear radiance `value` (sRGB-encoded in the capture)."""
    cap, hit = synthetic_capture(scene, W, H, 60.0, "reversed")
    cap.colour = np.full_like(cap.colour, to_srgb(np.float64(value)), dtype=np.float32)
    return cap, hit


def test_indirect_light_is_normalised(gpu):
    """Where every occluder presents radiance L and faces the pixel, each occluded share of the cosine-weighted
    hemisphere brings exactly its share of L: indirect = L (1 - AO) per pixel, before denoising, and a fully
    lit hemisphere gives L (normalised irradiance E / pi), not 2/pi L: the sectors have equal cosine-weighted
    measure. It holds against the directional ambient's unoccluded share (constant source), the occlusion the
    accurate composite takes ambient light by: what it takes in a direction is exactly what it gives back there,
    within the AO radius (no far steps) and with an indirect radius beyond it. Where a slice leaves the screen the
    plane beyond the edge occludes and lights the directions to its whole line, and AO only those inside the AO
    radius (_SSILVB_EDGE_PLANE and _SSILVB_EDGE_PLANE_AO, both the default); without the planes AO equals it within
    the AO radius."""
    L = 0.5
    cap, hit = uniform_capture("groove", L)
    surface = np.isfinite(hit.z)[2:-2, 2:-2]  # the outermost pixels see too little to hold it
    for radius, planes in (("0.05", "1"), ("4", "1"), ("0.05", "0")):  # no far steps; the default beyond the AO radius
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0,
                         defines={"_SSILVB_EDGE_PLANE": planes, "_SSILVB_EDGE_PLANE_AO": planes},
                         uniforms={"SSILVB_Quality": "2", "SSILVB_Thickness": "10", "SSILVB_IndirectRadius": radius})
        s = res.outputs["SSILVB_SlicesTex"][2:-2, 2:-2]
        vis = res.outputs["SSILVB_SlicesAmbientTex"][2:-2, 2:-2, 0]
        gi, open_ = s[..., 0][surface], vis[surface]
        err = np.abs(gi - L * (1 - open_))
        assert err.max() < 2e-3, f"indirect radius {radius}, planes {planes}: {err.max():.4f}"
        assert (1 - open_).max() > 0.3  # the groove does occlude: the test is not vacuous
        ao = s[..., 3][surface]
        if planes == "0":  # without the planes, within the AO radius, AO is that occlusion
            assert np.abs(ao - open_).max() < 2e-3
        if radius == "0.05":
            # Against the ray-cast reference (AO within the AO radius): the bounce from the groove's walls is L times
            # the occluded fraction.
            ys, xs, ref = reference_ao("groove", hit, min_z=2.5)
            denoised = res.outputs["SSILVB_DenoisedTex"][..., 0][ys, xs]
            assert np.abs(denoised - L * (1 - ref)).mean() < 0.035 * L / 0.5, planes
        else:  # the wider radius finds more of the groove: more light than within the AO radius
            assert (1 - open_).mean() > (1 - ao).mean() + 0.01


@pytest.mark.parametrize("name", ["demo-room", "holdout-atrium", "colour-room"])
def test_indirect_kernel_removes_noise_and_keeps_light_and_ao(gpu, name):
    """Indirect light's own wider kernel (IndirectRows, then Denoised's columns) against the 5 x 5 kernel alone:
    the indirect error's fine detail (ao_noise's measure, against the reference indirect light) falls by at
    least 15 % (measured 21-31 %), its mean over the surfaces moves under 1 % (a normalised kernel moves light,
    it neither makes nor loses it), and AO and the directional ambient are bit-identical (they keep the 5 x 5)."""
    from harness.capture.calibrate import view_depth
    from harness.metrics import ao_noise
    cap = load_capture(REPO / "captures" / name)
    z = view_depth(cap.depth, cap.reshade_depth, cap.camera["near"])
    ref = cap.references["indirect"].mean(-1)
    sigma = cap.references["indirect_sigma"]
    sigma = sigma.mean(-1) if sigma.ndim == 3 else sigma
    runs = {taps: run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"_SSILVB_WIDE_TAPS": taps})
            for taps in ("0", "9")}
    noise = {t: ao_noise(r.result("indirect").mean(-1), ref, sigma, z) for t, r in runs.items()}
    assert noise["9"] < 0.85 * noise["0"], noise
    surface = ref >= 0
    mean = {t: r.result("indirect")[surface].mean() for t, r in runs.items()}
    assert abs(mean["9"] - mean["0"]) < 0.01 * mean["0"], mean
    assert np.array_equal(runs["9"].result("ao"), runs["0"].result("ao"))
    ambient = "SSILVB_DenoisedAmbientTex"
    assert np.array_equal(runs["9"].outputs[ambient], runs["0"].outputs[ambient])


def test_energy_bound(gpu):
    """Indirect light never exceeds what a fully visible hemisphere of the brightest input colour gives."""
    rng = np.random.default_rng(3)
    for scene in ("demo-room", "groove", "box-corner"):
        cap, hit = synthetic_capture(scene, W, H, 60.0, "reversed")
        cap.colour = rng.random(cap.colour.shape).astype(np.float32)  # any colours, bright specks included
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_FEATURES": "3"},
                         uniforms={"SSILVB_Quality": "3", "SSILVB_Thickness": "10"})
        lmax = to_linear(cap.colour.max())
        for tex in ("SSILVB_SlicesTex", "SSILVB_DenoisedTex"):
            gi = res.outputs[tex][..., :3]
            assert np.isfinite(gi).all() and gi.min() >= 0.0
            assert gi.max() <= lmax * 1.001, f"{scene} {tex}: {gi.max():.4f} > {lmax:.4f}"
        ao = res.outputs["SSILVB_DenoisedTex"][..., 3]
        assert ao.min() >= 0.0 and ao.max() <= 1.0 + 1e-3


@pytest.mark.parametrize("skip, tolerance", [
    ("_SSILVB_SKIP_NONEW", 0.0), ("_SSILVB_SKIP_FULLMASK", 0.0), ("_SSILVB_SKIP_SKY", 0.0),
    ("_SSILVB_SKIP_TINY", 1e-3),
])
def test_skips_do_not_change_the_image(gpu, skip, tolerance):
    """Each skip on versus off: identical outputs (or within the stated tolerance)."""
    cap = load_capture(REPO / "captures" / "demo-room")
    outs = []
    for value in ("1", "0"):
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={skip: value},
                         uniforms={"SSILVB_Quality": "2"})
        outs.append(res.outputs)
    for name in ("SSILVB_DenoisedTex", "SSILVB_DenoisedAmbientTex", "final"):
        diff = np.abs(outs[0][name] - outs[1][name]).max()
        assert diff <= tolerance, f"{skip}: {name} differs by {diff}"


def test_every_feature_toggle_and_preset_runs(gpu):
    """All feature levels, full and half resolution, every quality preset: compile, run, finite outputs."""
    cap, _ = synthetic_capture("demo-room", 64, 36, 60.0, "reversed")
    for features, half in itertools.product(("0", "1", "2", "3"), ("0", "1")):
        for quality in ("0", "1", "2", "3", "4"):
            res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0,
                             defines={"SSILVB_FEATURES": features, "SSILVB_HALF_RES": half},
                             uniforms={"SSILVB_Quality": quality})
            for name, data in res.outputs.items():
                assert np.isfinite(data).all(), f"features {features} half {half} quality {quality}: {name}"
            ao = res.outputs["SSILVB_DenoisedTex"][..., 3]
            assert 0.0 <= ao.min() and ao.max() <= 1.001


def test_half_resolution_tracks_full_resolution(gpu):
    cap, hit = synthetic_capture("groove", W, H, 60.0, "reversed")
    ao = {}
    for half in ("0", "1"):
        res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_HALF_RES": half},
                         uniforms={"SSILVB_Quality": "2"})
        assert res.outputs["SSILVB_SlicesTex"].shape[:2] == ((H, W) if half == "0" else (H // 2, W // 2))
        ao[half] = ao_of(res)
    surface = np.isfinite(hit.z)
    assert np.abs(ao["0"] - ao["1"])[surface].mean() < 0.03


def test_modern_and_vkbasalt_host_paths_are_identical(gpu):
    """ReShade 5+ macros (native countbits) and vkBasalt's (no BUFFER_COLOR_BIT_DEPTH: the shims) give
    bit-identical outputs."""
    for folder in sorted((REPO / "captures").glob("*/capture.json")):
        cap = load_capture(folder.parent)
        outs = [run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, modern_host=m,
                           defines={"SSILVB_FEATURES": "3", "SSILVB_DEBUG": "1"}).outputs for m in (True, False)]
        for name in outs[0]:
            assert np.array_equal(outs[0][name], outs[1][name]), f"{folder.parent.name}: {name} differs"


def test_sample_classes_debug(gpu):
    cap = load_capture(REPO / "captures" / "demo-room")
    res = run_effect(cap, SSILVB, device=gpu, repeat=1, warmup=0, defines={"SSILVB_DEBUG": "1"},
                     uniforms={"SSILVB_DebugView": "8"})
    d = res.outputs["SSILVB_SlicesDebugTex"]
    assert (d[..., :3].sum(axis=-1) <= 1.0 + 2 / 255).all()
    assert d[..., 0].max() > 0.1 and d[..., 2].max() > 0.05  # rejected and contributing samples exist
    final = res.outputs["final"]
    assert np.allclose(final[..., 1], final[..., 2], atol=1e-3)  # cyan/red palette: G == B


@pytest.mark.parametrize("effect, value", [(SSILVB, "1"), (HBIL, "1"), (SSILVB, "2")],
                         ids=["ssilvb", "hbil", "ssilvb-end"])
def test_the_plane_beyond_the_screens_edge(gpu, effect, value):
    """_SSILVB_EDGE_PLANE 1 (the default; here without the plane for AO) and 2 (also where a side's march ends): an
    open plane's continuation beyond the screen is the pixel's own tangent plane, so it occludes and lights
    nothing; on the floor-and-wall groove, whose planes run out of the frame, AO is untouched (bit for bit),
    directional ambient takes more occlusion, and indirect light comes closer to the Mitsuba reference, which
    counts the bounce of the off-screen floor and wall."""
    plane = {"_SSILVB_EDGE_PLANE": value, "_SSILVB_EDGE_PLANE_AO": "0"}  # the plane for light alone
    without = {"_SSILVB_EDGE_PLANE": "0", "_SSILVB_EDGE_PLANE_AO": "0"}
    for scene in ("plane-facing", "plane-open"):
        cap, hit = synthetic_capture(scene, W, H, 60.0, "reversed")
        res = run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines=plane)
        surface = np.isfinite(hit.z)[2:-2, 2:-2]
        ambient = res.outputs[res.declared["ao"][0].replace("DenoisedTex", "DenoisedAmbientTex")][2:-2, 2:-2, :3]
        assert ambient[surface].min() >= 0.99, f"{scene}: directional ambient {ambient[surface].min():.4f}"
        assert np.abs(res.result("indirect")).max() < 1e-3
    from harness.metrics import relative_errors
    cap = load_capture(REPO / "captures" / "groove")
    base, edge = (run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines=d) for d in (without, plane))
    assert np.array_equal(ao_of(base), ao_of(edge))
    amb = [r.outputs[r.declared["ao"][0].replace("DenoisedTex", "DenoisedAmbientTex")][..., :3].mean()
           for r in (base, edge)]
    assert amb[1] < amb[0] - 0.01
    ref = cap.references["indirect"]
    e0, e1 = (relative_errors(r.result("indirect"), ref) for r in (base, edge))
    assert e1["gi_bias"] > e0["gi_bias"] + 0.05 and e1["gi_rel_rmse"] < e0["gi_rel_rmse"]


@pytest.mark.parametrize("effect, features", [(SSILVB, "0"), (GTAO, "0"), (SSILVB, "2")],
                         ids=["ssilvb-ao", "gtao", "ssilvb-default"])
def test_the_plane_beyond_the_screens_edge_for_ao(gpu, effect, features):
    """_SSILVB_EDGE_PLANE_AO 1 (the default; here without the plane for light): an open plane's continuation
    beyond the screen occludes nothing (AO >= 0.99); on the groove, whose floor and wall run out of the frame, the
    part of their planes inside the AO radius occludes what the ray-cast reference's off-screen floor and wall
    occlude: AO MAE at Medium falls by a fifth or more (measured 0.0490 -> 0.0328 for the bitmask alone, 0.0457 ->
    0.0291 for GTAO, 0.0465 -> 0.0303 at default features)."""
    from harness.metrics import ao_errors
    medium = {"SSILVB_Quality": "1"}
    plane = {"SSILVB_FEATURES": features, "_SSILVB_EDGE_PLANE_AO": "1", "_SSILVB_EDGE_PLANE": "0"}
    without = {**plane, "_SSILVB_EDGE_PLANE_AO": "0"}
    for scene in ("plane-facing", "plane-open"):
        cap, hit = synthetic_capture(scene, W, H, 60.0, "reversed")
        ao = ao_of(run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines=plane, uniforms=medium))
        surface = np.isfinite(hit.z)[2:-2, 2:-2]
        assert ao[2:-2, 2:-2][surface].min() >= 0.99, f"{scene}: AO {ao[2:-2, 2:-2][surface].min():.4f}"
    cap = load_capture(REPO / "captures" / "groove")
    base, edge = (ao_errors(ao_of(run_effect(cap, effect, device=gpu, repeat=1, warmup=0, defines=d, uniforms=medium)),
                            cap.references["ao"])["ao_mae"] for d in (without, plane))
    assert edge < 0.8 * base, (base, edge)
