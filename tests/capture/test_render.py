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
    assert (np.abs(rendered.references["albedo"][surface] - hit.albedo[surface]).max(axis=-1) < 1e-3).mean() > 0.99  # half floats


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
    assert (r["ambient"][s] <= r["albedo"][s] * np.asarray(load_scene(SCENE_DIR / "demo-room.json")["ambient"]) + 1e-3).all()
    assert np.isfinite(r["final"]).all()
    assert rendered.reference_info["ao"]["radius"] == 1.5 and rendered.reference_info["ao"]["rays"] == 64


@pytest.mark.parametrize("change, message", [
    (lambda s: s.update(objects=[]), "objects must be a list of 1 to"),
    (lambda s: s["objects"].append({"type": "cone"}), "type must be plane, box or sphere"),
    (lambda s: s["objects"].append({"type": "box", "lo": [0, 0, 0], "hi": [0, 1, 1]}), "box lo must be below hi"),
    (lambda s: s["objects"].append({"type": "sphere", "centre": [0, 0, "x"], "radius": 1}), "centre: expected 3 numbers"),
    (lambda s: s.update(depth="sideways"), "depth must be one of"),
    (lambda s: s["camera"].update(fov_y_degrees=0), "camera.fov_y_degrees: expected a number in"),
])
def test_bad_scene_descriptions(tmp_path, change, message):
    s = json.loads((SCENE_DIR / "demo-room.json").read_text())
    change(s)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(s))
    with pytest.raises(CaptureError) as e:
        load_scene(p)
    assert message in str(e.value) and "bad.json" in str(e.value)
