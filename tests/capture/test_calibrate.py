"""`ssilvb calibrate`: the bundled captures are its test set. Each is calibrated from its raw depth and colour
alone (its settings stripped), under its own depth convention and under another one, and must come back with
its settings; values the frame cannot decide must be reported as unknown, never guessed."""
from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pytest

from harness.capture import load_capture, synth
from harness.capture.calibrate import CONVENTIONS_TRIED, FAR_KEY, FLAG_KEYS, Frame, calibrate, reencode, view_depth
from harness.capture.scene import Plane
from harness.cli import main

REPO = Path(__file__).resolve().parents[2]

CAPTURES = sorted(p.parent.name for p in (REPO / "captures").glob("*/capture.json"))
# Each capture is tried in its own convention and in one other, taken in turn, so every convention meets
# every kind of scene without 7 x 26 runs.
OTHER = list(CONVENTIONS_TRIED)


def _scene(name: str) -> dict:
    return json.loads((REPO / "captures" / "scenes" / f"{name}.json").read_text())


def _eye_height(scene: dict) -> float | None:
    """The camera sits at the origin: a floor plane y = offset is -offset below it."""
    floors = [o for o in scene["objects"] if o["type"] == "plane" and o["normal"] == [0, 1, 0]]
    return -floors[0]["offset"] if floors else None


def _fov_unobservable(scene: dict) -> bool:
    """A scene of boxes and planes along the view axes, without a sphere: scaling x and y maps it onto
    another valid scene, so no geometry tells its FOV."""
    planes_on_axes = all(sorted(map(abs, o["normal"])) == [0, 0, 1] for o in scene["objects"] if o["type"] == "plane")
    return planes_on_axes and not any(o["type"] == "sphere" for o in scene["objects"])


def _sphere_pixels(scene: dict, height: int) -> float:
    """The largest sphere's radius on screen, in pixels."""
    ty = math.tan(math.radians(scene["camera"]["fov_y_degrees"]) / 2)
    return max([o["radius"] / o["centre"][2] * height / (2 * ty) for o in scene["objects"]
                if o["type"] == "sphere"], default=0.0)


def _cases():
    for i, name in enumerate(CAPTURES):
        yield name, "own"
        yield name, OTHER[i % len(OTHER)]


@pytest.mark.parametrize("name,convention", list(_cases()))
def test_recovers_a_bundled_capture_from_its_frame_alone(name, convention):
    cap = load_capture(REPO / "captures" / name)
    near, far = cap.camera["near"], cap.camera["far"]
    z_true = view_depth(cap.depth, cap.reshade_depth, near)
    if convention == "own":
        raw, truth = cap.depth, dict(cap.reshade_depth)
    else:
        raw, truth = reencode(z_true, near, far, convention)
    scene = _scene(name)
    found = calibrate([Frame(name, raw, cap.colour)], eye_height=_eye_height(scene)).frames[name]

    # Depth flags: exact, or (only where the frame cannot tell) marked immaterial, and then the settings found
    # decode the same depth as the true ones, up to the scale the near plane sets.
    flags = {}
    for flag in FLAG_KEYS.values():
        f = found[f"reshade_depth.{flag}"]
        want = truth.get(flag, 1 if flag == FLAG_KEYS["reversed"] else 0)
        assert f.value is not None, f"{flag}: unknown ({f.evidence})"
        assert f.value == want or f.immaterial, f"{flag}: {f.value}, want {want} ({f.evidence})"
        flags[flag] = f.value
    mine = view_depth(raw, {**flags, FAR_KEY: truth[FAR_KEY]}, near)
    theirs = view_depth(raw, truth, near)
    sky = ~np.isfinite(theirs)
    assert (~np.isfinite(mine) == sky).all()
    ratio = mine[~sky] / theirs[~sky]
    assert ratio.max() / ratio.min() - 1 < 2e-3, "the flags found decode a different depth"

    fov = found["camera.fov_y_degrees"]
    if _fov_unobservable(scene):
        assert fov.value is None and "view axis" in fov.evidence, fov
    if _sphere_pixels(scene, cap.height) >= 10:
        assert fov.value is not None, f"a sphere of {_sphere_pixels(scene, cap.height):.0f} px: {fov.evidence}"
    if fov.value is not None:
        assert abs(fov.value - cap.camera["fov_y_degrees"]) <= 1.0, fov

    # Far plane: where given, it decodes view depth within 1 % (99th percentile) of the truth.
    fp = found[f"reshade_depth.{FAR_KEY}"]
    if fp.value is not None:
        z = view_depth(raw, {**flags, FAR_KEY: fp.value}, near)
        both = np.isfinite(z) & ~sky
        assert np.percentile(np.abs(z[both] / theirs[both] - 1), 99) < 0.01, fp
    else:
        assert fp.evidence

    # Near plane from the true eye height, where the FOV and far plane are known, within 5 %.
    nf = found["camera.near"]
    if nf.value is not None:
        assert abs(nf.value / near - 1) <= 0.05, nf
    elif _eye_height(scene) and fov.value is not None and fp.value is not None:
        pytest.fail(f"near plane unknown with FOV and far plane known: {nf.evidence}")


def test_the_bundled_set_measures_the_fov_of_every_capture_whose_geometry_holds_it():
    """Counted, so a regression that loses the FOV on scenes where it is measurable fails even when each case
    above still passes (they accept 'unknown' for small spheres)."""
    measured = []
    for name in CAPTURES:
        cap = load_capture(REPO / "captures" / name)
        f = calibrate([Frame(name, cap.depth, cap.colour)]).frames[name]["camera.fov_y_degrees"]
        if f.value is not None:
            measured.append(name)
    unobservable = [n for n in CAPTURES if _fov_unobservable(_scene(n))]
    assert not set(measured) & set(unobservable)
    assert len(measured) >= 12, measured


def _rotation(pitch: float, yaw: float) -> np.ndarray:
    p, y = math.radians(pitch), math.radians(yaw)
    rx = np.array([[1, 0, 0], [0, math.cos(p), -math.sin(p)], [0, math.sin(p), math.cos(p)]])
    ry = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    return rx @ ry


def _room(rotation: np.ndarray) -> list:
    """A closed room 6 m wide, 3 m high, camera 1.6 m above the floor, walls in different colours."""
    walls = [((0, 1, 0), -1.6, (0.6, 0.55, 0.5)), ((0, -1, 0), -1.4, (0.8, 0.8, 0.8)),
             ((1, 0, 0), -3.0, (0.7, 0.3, 0.3)), ((-1, 0, 0), -3.0, (0.3, 0.7, 0.3)),
             ((0, 0, -1), -8.0, (0.5, 0.5, 0.7)), ((0, 0, 1), -4.0, (0.5, 0.5, 0.5))]
    return [Plane(tuple(rotation @ np.array(n, float)), off, alb) for n, off, alb in walls]


@pytest.mark.parametrize("fov,pitch,yaw,convention", [(50, -15, 25, "standard"), (75, 10, -35, "reversed-infinite"),
                                                      (62, -25, 10, "logarithmic"), (40, -8, 40, "upside-down")])
def test_a_camera_turned_in_a_room_gives_its_fov_far_and_near_plane(fov, pitch, yaw, convention):
    """Where the camera is not aligned with the walls (every game), right angles give the FOV."""
    rot = _rotation(pitch, yaw)
    hit = synth.raycast(_room(rot), 320, 180, fov)
    raw, truth = synth.encode_depth(hit.z, 0.1, 100.0, convention)
    colour = synth.shade(hit, light_dir=tuple(rot @ np.array([-0.4, 0.8, -0.45])))
    found = calibrate([Frame("room", raw, colour)], eye_height=1.6).frames["room"]
    for flag in FLAG_KEYS.values():
        assert found[f"reshade_depth.{flag}"].value == truth.get(flag, 0), flag
    assert abs(found["camera.fov_y_degrees"].value - fov) <= 1.0
    far = found[f"reshade_depth.{FAR_KEY}"].value
    assert abs(far / truth[FAR_KEY] - 1) < 0.02 if truth[FAR_KEY] < 1e6 else far >= 1e6
    assert abs(found["camera.near"].value / 0.1 - 1) <= 0.05


def test_a_frame_without_planes_or_spheres_is_unknown_not_guessed():
    """Rolling ground (a sum of waves, no plane anywhere): nothing to fit the FOV, far plane or the
    logarithmic decoding to."""
    h, w = 180, 320
    ty = math.tan(math.radians(60) / 2)
    y, x = np.mgrid[0:h, 0:w]
    u, v = (2 * (x + 0.5) / w - 1) * ty * w / h, (1 - 2 * (y + 0.5) / h) * ty
    z = 6.0 + 1.2 * np.sin(3.1 * u + 0.4) * np.cos(2.3 * v) + 0.8 * np.sin(5.3 * v + 1.7 * u)
    raw, _ = synth.encode_depth(z, 0.1, 100.0, "reversed")
    colour = np.repeat((0.3 + 0.1 * np.sin(9 * u) * np.sin(7 * v))[..., None], 3, -1)
    found = calibrate([Frame("waves", raw, colour)], eye_height=1.7).frames["waves"]
    assert found["camera.fov_y_degrees"].value is None
    assert found[f"reshade_depth.{FAR_KEY}"].value is None
    assert found["camera.near"].value is None
    log = found[f"reshade_depth.{FLAG_KEYS['logarithmic']}"]
    assert log.value is None or log.immaterial


def test_view_depth_inverts_every_convention():
    """calibrate's decoding is ReShade's linearisation: it returns the view depth the synthetic encoder wrote."""
    z = np.linspace(0.2, 90.0, 64 * 64).reshape(64, 64)
    for convention in ["standard", "reversed", "logarithmic", "upside-down", "mirrored"]:
        raw, settings = reencode(z, 0.1, 100.0, convention)
        np.testing.assert_allclose(view_depth(raw, settings, 0.1), z, rtol=2e-4)


def _stripped(tmp_path, name: str):
    dst = tmp_path / name
    shutil.copytree(REPO / "captures" / name, dst)
    meta = json.loads((dst / "capture.json").read_text())
    meta.pop("camera")
    meta.pop("reshade_depth")
    (dst / "capture.json").write_text(json.dumps(meta))
    return dst


def test_cli_writes_the_values_into_a_stripped_capture(tmp_path, capsys):
    dst = _stripped(tmp_path, "demo-room")
    out = tmp_path / "calibration.json"
    assert main(["calibrate", str(dst), "--eye-height", "1.5", "--json", str(out), "--write-capture",
                 "--plot", str(tmp_path / "evidence.png")]) == 0
    assert (tmp_path / "evidence.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    printed = capsys.readouterr().out
    assert "camera.fov_y_degrees" in printed and "RESHADE_DEPTH_INPUT_IS_REVERSED" in printed
    result = json.loads(out.read_text())["demo-room"]
    assert result["reshade_depth"]["RESHADE_DEPTH_INPUT_IS_REVERSED"]["value"] == 1
    assert 0 < result["camera"]["fov_y_degrees"]["confidence"] <= 1
    cap = load_capture(dst)  # a whole capture again
    assert abs(cap.camera["fov_y_degrees"] - 60) <= 1 and abs(cap.camera["near"] / 0.1 - 1) <= 0.05
    assert cap.reshade_depth[FLAG_KEYS["reversed"]] == 1


def test_cli_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys):
    dst = _stripped(tmp_path, "demo-room")
    before = (dst / "capture.json").read_bytes()
    assert main(["calibrate", str(dst), "--known-distance", "400", "10", "2.0", "--write-capture"]) == 2
    assert "outside the 320x180 frame" in capsys.readouterr().err
    assert main(["calibrate", str(dst), "--eye-height", "-1", "--write-capture"]) == 2
    assert "--eye-height" in capsys.readouterr().err
    assert (dst / "capture.json").read_bytes() == before
    (dst / "depth.exr").write_bytes(b"not an exr")
    assert main(["calibrate", str(dst)]) == 2
    assert "depth.exr" in capsys.readouterr().err


def test_known_distance_gives_the_near_plane_without_the_fov(tmp_path):
    """A depth at one pixel scales the frame even where the FOV is unknown (box-corner)."""
    cap = load_capture(REPO / "captures" / "box-corner")
    z = view_depth(cap.depth, cap.reshade_depth, cap.camera["near"])
    found = calibrate([Frame("box-corner", cap.depth, cap.colour)], known_distance=(160, 150, float(z[150, 160])))
    near = found.frames["box-corner"]["camera.near"]
    assert found.frames["box-corner"]["camera.fov_y_degrees"].value is None
    assert abs(near.value / cap.camera["near"] - 1) <= 0.01, near


def test_frames_of_one_game_add_up_and_frames_of_two_disagree():
    """Six bundled frames share one camera: together they give its FOV (only border-light has a sphere) and an
    infinite far plane. demo-room (60 degrees) and hdr-plaza (50) do not: calibrate says they disagree."""
    names = ["border-light", "columns", "creases", "pole", "shelves", "stairs-below"]
    frames = [Frame(n, load_capture(REPO / "captures" / n).depth, load_capture(REPO / "captures" / n).colour)
              for n in names]
    together = calibrate(frames, eye_height=1.5).frames
    for n in names:
        assert abs(together[n]["camera.fov_y_degrees"].value - 60) <= 1
        assert together[n][f"reshade_depth.{FAR_KEY}"].value >= 1e6
        assert abs(together[n]["camera.near"].value / 0.1 - 1) <= 0.05
    two = [Frame(n, load_capture(REPO / "captures" / n).depth, load_capture(REPO / "captures" / n).colour)
           for n in ("demo-room", "hdr-plaza")]
    apart = calibrate(two).frames["hdr-plaza"]
    assert apart["camera.fov_y_degrees"].value is None and "disagree" in apart["camera.fov_y_degrees"].evidence


@pytest.mark.parametrize("name", CAPTURES)
def test_a_known_near_plane_and_eye_height_give_the_fov_from_the_floor(name):
    """Where angles cannot tell the FOV (a camera along the axes of every wall), the floor can when the eye
    height and the near plane (an engine's default) are known: every bundled capture with a floor."""
    cap = load_capture(REPO / "captures" / name)
    scene = _scene(name)
    eye = _eye_height(scene)
    f = calibrate([Frame(name, cap.depth, cap.colour)], eye_height=eye, near=cap.camera["near"]).frames[name]
    fov = f["camera.fov_y_degrees"]
    if eye is None:
        assert fov.value is None or not _fov_unobservable(scene)
    else:
        assert fov.value is not None and abs(fov.value - cap.camera["fov_y_degrees"]) <= 1.0, fov
    assert f["camera.near"].value == cap.camera["near"] and f["camera.near"].evidence == "given"
