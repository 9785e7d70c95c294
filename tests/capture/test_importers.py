"""Importers: small files in each add-on's format become captures that decode to the frame's view depth."""
from __future__ import annotations

import json

import numpy as np
import OpenImageIO as oiio
import pytest

from harness.capture import load_capture, synth
from harness.capture.importers import import_capture
from harness.cli import main
from harness.errors import CaptureError
from harness.run import run_effect

W, H, FOV = 48, 27, 60.0


def save(path, data, fmt="float"):
    data = np.ascontiguousarray(data)
    if data.ndim == 2:
        data = data[..., None]
    out = oiio.ImageOutput.create(str(path))
    assert out.open(str(path), oiio.ImageSpec(data.shape[1], data.shape[0], data.shape[2], fmt))
    assert out.write_image(data)
    out.close()


@pytest.fixture
def frame():
    colour, raw, camera, settings, hit = synth.make("sphere", W, H, FOV, "standard", 0.1, 100.0)
    return colour, hit


def view_z(cap, gpu):
    return run_effect(cap, device=gpu, repeat=1, warmup=0).outputs["SSILVB_ViewDepthTex"][..., 0]


def test_frame_capture_linearised_exr_and_bmp(tmp_path, frame, gpu):
    colour, hit = frame
    F = 1000.0  # ReShade's linearised depth of a game with near 0.1 and far 100: (z - n) / (f - n)
    lin = np.clip((hit.z - 0.1) / (100.0 - 0.1), 0, 1).astype(np.float32)
    save(tmp_path / "depth.exr", np.repeat(lin[..., None], 3, axis=2))
    save(tmp_path / "colour.bmp", (np.clip(colour, 0, 1) * 255).astype(np.uint8), "uint8")
    out = import_capture("frame-capture", tmp_path / "cap", tmp_path / "depth.exr", tmp_path / "colour.bmp",
                         fov=FOV, far_plane=F, near=0.1)
    cap = load_capture(out)
    assert np.allclose(cap.colour, colour, atol=1 / 255 + 1e-3)
    z = view_z(cap, gpu)
    s = np.isfinite(hit.z)
    assert np.max(np.abs(z[s] - hit.z[s]) / hit.z[s]) < 1e-3


def test_seri14_tiff(tmp_path, frame, gpu):
    colour, hit = frame
    raw, _ = synth.encode_depth(hit.z, 0.1, 100.0, "standard")
    save(tmp_path / "depth.tiff", raw)
    save(tmp_path / "shot.png", (np.clip(colour, 0, 1) * 255).astype(np.uint8), "uint8")
    out = import_capture("seri14", tmp_path / "cap", tmp_path / "depth.tiff", tmp_path / "shot.png", fov=FOV,
                         far_plane=1000.0, near=0.1)
    z = view_z(load_capture(out), gpu)
    s = np.isfinite(hit.z)
    assert np.max(np.abs(z[s] - hit.z[s]) / hit.z[s]) < 1e-4


def test_reshade_cv_npy_and_meta(tmp_path, frame, gpu, capsys):
    colour, hit = frame
    raw, _ = synth.encode_depth(hit.z, 0.1, 100.0, "reversed")
    np.save(tmp_path / "depth.npy", raw)
    (tmp_path / "meta.json").write_text(json.dumps({"fov_v_degrees": FOV, "fov_h_degrees": 90.0}))
    rc = main(["capture", "import", "reshade-cv", "--depth", str(tmp_path / "depth.npy"), "--meta",
               str(tmp_path / "meta.json"), "--reversed", "--near", "0.1", "--out", str(tmp_path / "cap")])
    assert rc == 0 and "ok" in capsys.readouterr().out
    cap = load_capture(tmp_path / "cap")
    assert cap.camera["fov_y_degrees"] == FOV
    z = view_z(cap, gpu)
    s = np.isfinite(hit.z)
    assert np.max(np.abs(z[s] - hit.z[s]) / hit.z[s]) < 1e-4


def test_importer_errors(tmp_path):
    np.save(tmp_path / "bad.npy", np.zeros((2, 3, 4)))
    with pytest.raises(CaptureError, match=r"bad\.npy: expected a 2-D numeric depth array"):
        import_capture("reshade-cv", tmp_path / "c", tmp_path / "bad.npy", fov=60)
    np.save(tmp_path / "d.npy", np.zeros((4, 5), np.float32))
    (tmp_path / "junk.exr").write_bytes(b"not an exr")
    with pytest.raises(CaptureError, match=r"junk\.exr: not a readable image"):
        import_capture("frame-capture", tmp_path / "c", tmp_path / "junk.exr", fov=60)
    save(tmp_path / "small.png", np.zeros((3, 3, 3), np.uint8), "uint8")
    with pytest.raises(CaptureError, match=r"small\.png: colour is 3x3, depth is 5x4"):
        import_capture("reshade-cv", tmp_path / "c", tmp_path / "d.npy", tmp_path / "small.png", fov=60)
    assert not (tmp_path / "c").exists()


def test_the_command_line_offers_every_importer():
    from harness.capture.importers import IMPORTERS
    from harness.cli import build_parser
    for name in IMPORTERS:
        a = build_parser().parse_args(["capture", "import", name, "--depth", "d", "--out", "o", "--fov", "60"])
        assert a.source == name


def test_an_import_that_would_not_validate_writes_nothing(tmp_path, frame):
    colour, hit = frame
    raw, _ = synth.encode_depth(hit.z, 0.1, 100.0, "standard")
    save(tmp_path / "depth.tiff", raw)
    with pytest.raises(CaptureError, match="--reversed and --upside-down do not apply"):
        import_capture("seri14", tmp_path / "cap", tmp_path / "depth.tiff", fov=FOV, reversed_depth=True)
    with pytest.raises(CaptureError, match=str(tmp_path / "cap")):  # named as the capture, not the staging folder
        import_capture("seri14", tmp_path / "cap", tmp_path / "depth.tiff", fov=FOV, near=-1.0)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["depth.tiff"]  # no capture, no staging folder


def test_reshade_cv_horizontal_fov_and_linear_colour(tmp_path, frame):
    """meta.json with only fov_h_degrees: the vertical FOV at the depth's aspect; --encoding linear for an HDR
    back buffer."""
    colour, hit = frame
    raw, _ = synth.encode_depth(hit.z, 0.1, 100.0, "reversed")
    np.save(tmp_path / "depth.npy", raw)
    h_fov = 2 * np.degrees(np.arctan(np.tan(np.radians(FOV) / 2) * W / H))
    (tmp_path / "meta.json").write_text(json.dumps({"fov_h_degrees": h_fov}))
    save(tmp_path / "hdr.exr", np.full((H, W, 3), 4.0, np.float32))
    out = import_capture("reshade-cv", tmp_path / "cap", tmp_path / "depth.npy", tmp_path / "hdr.exr",
                         tmp_path / "meta.json", reversed_depth=True, near=0.1, encoding="linear")
    cap = load_capture(out)
    assert abs(cap.camera["fov_y_degrees"] - FOV) < 1e-9 and cap.colour_encoding == "linear"
    assert float(cap.colour.max()) == 4.0
    (tmp_path / "meta.json").write_text(json.dumps({"fov_h_degrees": "wide"}))
    with pytest.raises(CaptureError, match=r"meta\.json: fov_h_degrees must be a number"):
        import_capture("reshade-cv", tmp_path / "c2", tmp_path / "depth.npy", meta_file=tmp_path / "meta.json")


def test_import_without_fov_then_calibrate_fills_the_camera(tmp_path, capsys):
    """A frame whose add-on records no FOV imports with no camera, and calibrate --write-capture completes it."""
    src = load_capture("captures/demo-room")
    np.save(tmp_path / "depth.npy", src.depth)
    save(tmp_path / "colour.exr", src.colour)
    rc = main(["capture", "import", "reshade-cv", "--depth", str(tmp_path / "depth.npy"), "--colour",
               str(tmp_path / "colour.exr"), "--out", str(tmp_path / "cap")])
    assert rc == 0 and "calibrate CAPTURE --write-capture" in capsys.readouterr().err
    with pytest.raises(CaptureError, match="must be an object with fov_y_degrees.*calibrate"):
        load_capture(tmp_path / "cap")
    assert main(["calibrate", str(tmp_path / "cap"), "--eye-height", "1.5", "--write-capture"]) == 0
    cap = load_capture(tmp_path / "cap")
    assert abs(cap.camera["fov_y_degrees"] - 60) <= 1 and cap.reshade_depth["RESHADE_DEPTH_INPUT_IS_REVERSED"] == 1


def test_quantised_depth_is_warned_about(tmp_path, capsys):
    """Depth saved at 8 bits holds terraces the effect takes for steps: import says so."""
    ramp = np.linspace(0.05, 0.95, 64 * 64).reshape(64, 64).astype(np.float32)
    np.save(tmp_path / "d8.npy", np.round(ramp * 255) / 255)
    rc = main(["capture", "import", "reshade-cv", "--depth", str(tmp_path / "d8.npy"), "--fov", "60",
               "--out", str(tmp_path / "cap8")])
    assert rc == 0 and "distinct depth values over 4096 pixels: 8-bit depth?" in capsys.readouterr().err
    np.save(tmp_path / "d32.npy", ramp)
    assert main(["capture", "import", "reshade-cv", "--depth", str(tmp_path / "d32.npy"), "--fov", "60",
                 "--out", str(tmp_path / "cap32")]) == 0
    assert "distinct depth values" not in capsys.readouterr().err
