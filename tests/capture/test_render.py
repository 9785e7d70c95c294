"""The Mitsuba reference renderer: its G-buffer agrees with the analytic ray caster, its AO agrees with the
independent numpy ray caster within their noise, its references are self-consistent, and bad scene
descriptions are rejected with the file and field."""
from __future__ import annotations

import json

import numpy as np
import pytest

from conftest import angle_deg
from harness.capture import load_capture, synth
from harness.capture.render import render
from harness.capture.scene import SCENE_DIR, load_scene
from harness.errors import CaptureError
from harness.io import to_linear
from harness.run import REPO

W, H = 40, 24


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    out = tmp_path_factory.mktemp("render") / "demo-room"
    render(SCENE_DIR / "demo-room.json", W, H, spp=64, out=out, progress=None)
    return load_capture(out)


def test_gbuffer_matches_the_analytic_ray_caster(rendered):
    scene = load_scene(SCENE_DIR / "demo-room.json")
    hit = synth.raycast(scene["objects"], W, H, scene["camera"]["fov_y_degrees"])
    raw, _ = synth.encode_depth(hit.z, scene["camera"]["near"], scene["camera"]["far"], scene["depth"])
    assert np.abs(rendered.depth - raw).max() < 1e-5
    surface = np.isfinite(hit.z)
    # (A ray through a box's edge may be given either face's normal by the two tracers.)
    assert (angle_deg(rendered.references["normals"][surface], hit.normal[surface]) < 0.1).mean() > 0.99
    albedo_error = np.abs(rendered.references["albedo"][surface] - hit.albedo[surface]).max(axis=-1)
    assert (albedo_error < 1e-3).mean() > 0.99  # half floats


def test_ao_agrees_with_the_independent_ray_caster(rendered):
    scene = load_scene(SCENE_DIR / "demo-room.json")
    hit = synth.raycast(scene["objects"], W, H, scene["camera"]["fov_y_degrees"])
    s = np.isfinite(hit.z)
    ref = synth.ambient_occlusion(scene["objects"], hit.position[s], hit.normal[s], scene["ao_radius"], strata=8)
    mi, sigma = rendered.references["ao"][s], rendered.references["ao_sigma"][s]
    both = np.sqrt(sigma ** 2 + np.maximum(ref * (1 - ref), 1 / 64) / 64)
    assert abs((mi - ref).mean()) < 3 * np.sqrt((both ** 2).sum()) / s.sum() + 0.005
    assert (np.abs(mi - ref) <= 4 * both + 0.02).mean() > 0.99


def test_references_are_consistent(rendered):
    r = rendered.references
    s = r["ao"] >= 0
    assert s.mean() > 0.5 and (r["ao"][s] <= 1).all()
    assert (r["indirect"][s] >= 0).all() and (r["indirect_sigma"][s] >= 0).all()
    # The within-radius bounce is the same estimate over a subset of the hits.
    assert (r["indirect_near"][s] <= r["indirect"][s] + 1e-3).all() and (r["indirect_near"][s] >= 0).all()
    # Ground truth = direct + occluded ambient + albedo x indirect: brighter than the presented frame's direct
    # part, and the presented frame (unoccluded ambient) is brighter than its occluded-ambient version.
    ambient = np.asarray(load_scene(SCENE_DIR / "demo-room.json")["ambient"])
    assert (r["ambient"][s] <= r["albedo"][s] * ambient + 1e-3).all()
    assert np.isfinite(r["final"]).all()
    assert rendered.reference_info["ao"]["radius"] == 1.5 and rendered.reference_info["ao"]["rays"] == 64


@pytest.mark.parametrize("change, message", [
    (lambda s: s.update(objects=[]), "objects must be a list of 1 to"),
    (lambda s: s["objects"].append({"type": "cone"}), "type must be plane, box or sphere"),
    (lambda s: s["objects"].append({"type": "box", "lo": [0, 0, 0], "hi": [0, 1, 1]}), "box lo must be below hi"),
    (lambda s: s["objects"].append({"type": "sphere", "centre": [0, 0, "x"], "radius": 1}),
     "centre: expected 3 numbers"),
    (lambda s: s.update(depth="sideways"), "depth must be one of"),
    (lambda s: s["camera"].update(fov_y_degrees=0), "camera.fov_y_degrees: expected a number in"),
    (lambda s: s.update(lights=[{"position": [0, 1, 2]}]), "lights[0].intensity: expected 3 numbers"),
    (lambda s: s.update(lights=[{"position": [0, 1, 2], "intensity": [1, 1, 1], "range": 3}]),
     "must be an object with position and intensity"),
    (lambda s: s.update(game_ao={"radius": 0}), "game_ao.radius: expected a number in"),
    (lambda s: s.update(sky=[1, 1]), "sky: expected 3 numbers"),
])
def test_bad_scene_descriptions(tmp_path, change, message):
    s = json.loads((SCENE_DIR / "demo-room.json").read_text())
    change(s)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(s))
    with pytest.raises(CaptureError) as e:
        load_scene(p)
    assert message in str(e.value) and "bad.json" in str(e.value)


EMITTERS = {
    "description": "an emissive box and an emissive sphere above a floor, in front of a wall",
    "camera": {"fov_y_degrees": 60.0, "near": 0.1, "far": 100.0}, "depth": "reversed", "colour_encoding": "linear",
    "sun": {"direction": [-0.4, 0.8, -0.45], "irradiance": [1.0, 1.0, 1.0]}, "ambient": [0.05, 0.05, 0.05],
    "ao_radius": 1.5,
    "objects": [
        {"type": "plane", "normal": [0, 1, 0], "offset": -1.0, "albedo": [0.5, 0.5, 0.5]},
        {"type": "plane", "normal": [0, 0, -1], "offset": -6.0, "albedo": [0.6, 0.6, 0.6]},
        {"type": "box", "lo": [-1.2, -1.0, 4.0], "hi": [-0.6, -0.9, 4.6], "emission": [20.0, 15.0, 8.0]},
        {"type": "sphere", "centre": [0.9, -0.6, 4.5], "radius": 0.25, "emission": [10.0, 12.0, 20.0]},
    ],
}


def test_light_sampling_agrees_with_cosine_rays_alone(tmp_path):
    """Multiple importance sampling of the emitters changes the noise, not the mean: against cosine rays alone
    with 4x the directions, the mean indirect light agrees within its standard error, and the noise drops."""
    scene = tmp_path / "emitters.json"
    scene.write_text(json.dumps(EMITTERS))
    w, h = 32, 18
    mis = load_capture(render(scene, w, h, spp=64, out=tmp_path / "mis", progress=None))
    cos = load_capture(render(scene, w, h, spp=256, out=tmp_path / "cos", progress=None, light_sampling=False))
    s = mis.references["ao"] >= 0
    for name in ("indirect", "indirect_near"):
        a, b = mis.references[name][s].astype(float), cos.references[name][s].astype(float)
        se = np.sqrt((mis.references["indirect_sigma"][s].astype(float) ** 2).sum(0)
                      + (cos.references["indirect_sigma"][s].astype(float) ** 2).sum(0)) / s.sum()
        assert (np.abs(a.mean(0) - b.mean(0)) < 4 * se + 2e-3 * b.mean(0)).all(), (name, a.mean(0), b.mean(0), se)

    def rel(c):  # relative noise of the indirect light
        sigma = np.sqrt((c.references["indirect_sigma"][s].astype(float) ** 2).mean())
        return sigma / c.references["indirect"][s].mean()
    assert rel(mis) < 0.5 * rel(cos)  # with a quarter of the directions


def test_standard_errors_are_honest(tmp_path):
    """Two renders with different seeds differ as their reported standard errors say: the collapsed-strata
    estimate is conservative (at least the measured noise) but not loose by more than 2.5x."""
    a, b = (load_capture(render(SCENE_DIR / "demo-room.json", W, H, spp=64, out=tmp_path / str(seed), seed=seed,
                                progress=None)) for seed in (1, 2))
    s = a.references["ao"] >= 0
    for name in ("ao", "indirect"):
        measured = np.sqrt(((a.references[name][s].astype(float) - b.references[name][s]) ** 2).mean() / 2)
        reported = np.sqrt((a.references[f"{name}_sigma"][s].astype(float) ** 2).mean())
        assert measured <= reported <= 2.5 * measured, (name, measured, reported)


def test_spp_must_pair_strata(tmp_path):
    with pytest.raises(CaptureError, match="square of an even number"):
        render(SCENE_DIR / "demo-room.json", 8, 8, spp=25, out=tmp_path / "x", progress=None)


LAMP = {
    "description": "a floor and a wall lit by one lamp, with a sky box that lights nothing",
    "camera": {"fov_y_degrees": 60.0, "near": 0.1, "far": 100.0}, "depth": "reversed", "colour_encoding": "linear",
    "sun": {"irradiance": [0.0, 0.0, 0.0]}, "ambient": [0.0, 0.0, 0.0], "sky": [0.3, 0.4, 0.6],
    "lights": [{"position": [0.5, 0.5, 3.0], "intensity": [2.0, 1.5, 1.0]}], "ao_radius": 1.0,
    "objects": [
        {"type": "plane", "normal": [0, 1, 0], "offset": -1.0, "albedo": [0.5, 0.5, 0.5]},
        {"type": "plane", "normal": [0, 0, -1], "offset": -5.0, "albedo": [0.6, 0.6, 0.6]},
    ],
}


def test_a_lamp_lights_as_its_inverse_square_and_the_sky_box_lights_nothing(tmp_path):
    """A point light of intensity I presents albedo I cos / (pi r^2) on every surface it sees; with no sun and
    no ambient term that is the whole frame, the sky box shows its colour, and the ambient references are 0."""
    (tmp_path / "lamp.json").write_text(json.dumps(LAMP))
    cap = load_capture(render(tmp_path / "lamp.json", W, H, spp=16, out=tmp_path / "lamp", progress=None))
    r = cap.references
    s = r["albedo"][..., 0] >= 0
    scene = load_scene(tmp_path / "lamp.json")
    hit = synth.raycast(scene["objects"], W, H, scene["camera"]["fov_y_degrees"])
    v = np.asarray(LAMP["lights"][0]["position"]) - hit.position[s]
    r2 = (v * v).sum(-1)
    cos = np.clip((hit.normal[s] * v).sum(-1) / np.sqrt(r2), 0, None)
    expected = hit.albedo[s] * np.asarray(LAMP["lights"][0]["intensity"]) * (cos / (np.pi * r2))[:, None]
    assert np.allclose(cap.colour[s], expected, rtol=2e-3, atol=1e-4)
    assert np.allclose(cap.colour[~s], LAMP["sky"], atol=1e-3)
    assert np.abs(r["presented_ambient"][s]).max() == 0 and np.abs(r["ambient"][s]).max() == 0
    assert r["indirect"][s].mean() > 0.005  # the lit floor and wall light each other


def test_the_games_own_ao_darkens_the_presented_ambient_term(tmp_path):
    """With game_ao, the presented ambient share is albedo x ambient x the game's AO (0 to 1, darker in the
    groove's crease), the ground truth keeps the true sky visibility, and presented_ambient is the colour's
    ambient part; without it, presented_ambient is albedo x ambient."""
    s = json.loads((SCENE_DIR / "groove.json").read_text())
    s.update(game_ao={"radius": 0.8}, sun={"irradiance": [0.0, 0.0, 0.0]})
    (tmp_path / "g.json").write_text(json.dumps(s))
    cap = load_capture(render(tmp_path / "g.json", W, H, spp=64, out=tmp_path / "g", progress=None))
    r = cap.references
    m = r["albedo"][..., 0] >= 0
    A = np.asarray(s["ambient"])
    game_ao = r["presented_ambient"][m][:, 1] / (r["albedo"][m][:, 1] * A[1])
    assert game_ao.min() >= 0 and game_ao.max() <= 1.01 and game_ao.min() < 0.8 and game_ao.max() > 0.95
    assert np.allclose(to_linear(cap.colour)[m], r["presented_ambient"][m], rtol=0.01, atol=2e-3)  # no sun
    # Game AO within 0.8 against AO within the reference radius (1.5): both darken the crease.
    assert np.corrcoef(game_ao, r["ao"][m])[0, 1] > 0.8
    plain = load_capture(REPO / "captures" / "groove")
    pm = plain.references["albedo"][..., 0] >= 0
    assert np.allclose(plain.references["presented_ambient"][pm], plain.references["albedo"][pm] * A, rtol=5e-3)
