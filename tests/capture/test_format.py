"""The capture format: round trip, the bundled captures, and a clear message for each kind of bad capture."""
from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from harness.capture import find_captures, load_capture, synth, write_capture
from harness.errors import CaptureError
from harness.io import read_image, write_exr

REPO = Path(__file__).resolve().parents[2]


def make(tmp_path: Path, name="cap") -> Path:
    colour, raw, camera, settings, _ = synth.make("sphere", 24, 16, 60.0, "reversed")
    return write_capture(tmp_path / name, colour, raw, camera, settings, "srgb", "test")


def test_round_trip(tmp_path):
    colour, raw, camera, settings, _ = synth.make("box-corner", 24, 16, 70.0, "logarithmic")
    write_capture(tmp_path / "c", colour, raw, camera, settings, "srgb")
    cap = load_capture(tmp_path / "c")
    assert (cap.width, cap.height) == (24, 16)
    assert np.array_equal(cap.depth, raw)  # depth is stored as 32-bit float: exact
    assert np.allclose(cap.colour, colour, atol=1e-3)  # colour as half
    assert cap.camera["fov_y_degrees"] == 70.0
    assert cap.definitions()["RESHADE_DEPTH_INPUT_IS_LOGARITHMIC"] == "1"


def test_bundled_captures_load():
    caps = find_captures(REPO / "captures")
    bench = find_captures(REPO / "captures" / "bench")
    assert caps, "no capture under captures/"
    assert [f.name for f in bench] == [f.name for f in caps], "every scene has a bench-size capture"
    for folder in caps + bench:
        cap = load_capture(folder)  # validates everything load_capture checks
        assert cap.colour.shape == (cap.height, cap.width, 3)
        if folder.parent.name == "bench":
            assert (cap.width, cap.height) == (960, 540)


def test_bench_captures_meet_their_noise_targets():
    """Bench-size references: mean AO standard error <= 0.01; indirect light's relative noise (RMS standard
    error / mean) <= 5 %."""
    for folder in find_captures(REPO / "captures" / "bench"):
        r = load_capture(folder).references
        s = r["ao"] >= 0
        assert r["ao_sigma"][s].mean() <= 0.01, folder.name
        rms = float(np.sqrt((r["indirect_sigma"][s].astype(np.float64) ** 2).mean()))
        assert rms / float(r["indirect"][s].mean()) <= 0.05, (folder.name, rms / float(r["indirect"][s].mean()))


def test_no_overwrite_unless_asked(tmp_path):
    make(tmp_path)
    colour, raw, camera, settings, _ = synth.make("sphere", 24, 16)
    with pytest.raises(CaptureError, match="already exists"):
        write_capture(tmp_path / "cap", colour, raw, camera, settings)
    write_capture(tmp_path / "cap", colour, raw, camera, settings, overwrite=True)
    assert load_capture(tmp_path / "cap").reshade_depth["RESHADE_DEPTH_INPUT_IS_REVERSED"] == 0


def edit_meta(folder: Path, change):
    meta = json.loads((folder / "capture.json").read_text())
    change(meta)
    (folder / "capture.json").write_text(json.dumps(meta))


@pytest.mark.parametrize("change, message", [
    (lambda m: m.pop("camera"), "'camera' must be an object"),
    (lambda m: m["camera"].pop("fov_y_degrees"), "camera.fov_y_degrees is required"),
    (lambda m: m["camera"].update(fov_y_degrees=500), "camera.fov_y_degrees must be a number in"),
    (lambda m: m.update(width=10**6, height=10**6), "exceeds the limit"),
    (lambda m: m.update(width=25), "image is 24x16, capture.json says 25x16"),
    (lambda m: m["depth"].update(file="../../etc/passwd"), "plain file name inside the capture folder"),
    (lambda m: m["colour"].update(encoding="rec2020"), "colour.encoding must be one of"),
    (lambda m: m["reshade_depth"].update(RESHADE_DEPTH_INPUT_IS_REVERSED=7), "must be a number in [0, 1]"),
    (lambda m: m["reshade_depth"].update(EVIL="__import__('os')"), "not a ReShade depth setting"),
    (lambda m: m.update(version=99), "'version' must be 1"),
])
def test_bad_metadata(tmp_path, change, message):
    folder = make(tmp_path)
    edit_meta(folder, change)
    with pytest.raises(CaptureError) as e:
        load_capture(folder)
    assert message in str(e.value) and "cap" in str(e.value)


def test_bad_files(tmp_path):
    folder = make(tmp_path)
    (folder / "capture.json").write_text("{ not json")
    with pytest.raises(CaptureError, match=r"capture\.json: not valid JSON"):
        load_capture(folder)

    folder = make(tmp_path, "trunc")
    data = (folder / "depth.exr").read_bytes()
    (folder / "depth.exr").write_bytes(data[: len(data) // 3])
    with pytest.raises(CaptureError, match=r"depth\.exr: (truncated|not a readable)"):
        load_capture(folder)

    folder = make(tmp_path, "swap")  # colour where depth belongs: wrong channels
    shutil.copy(folder / "colour.exr", folder / "depth.exr")
    with pytest.raises(CaptureError, match=r"depth\.exr: channels B, G, R; expected \(Z\)"):
        load_capture(folder)

    folder = make(tmp_path, "gone")
    (folder / "colour.exr").unlink()
    with pytest.raises(CaptureError, match=r"colour\.exr: missing"):
        load_capture(folder)

    folder = make(tmp_path, "nan")
    colour, raw, camera, settings, _ = synth.make("sphere", 24, 16)
    raw[3, 3] = np.nan
    write_capture(folder, colour, raw, camera, settings, overwrite=True)
    with pytest.raises(CaptureError, match=r"depth\.exr: holds NaN"):
        load_capture(folder)


def test_depth_outside_the_unit_range_is_rejected(tmp_path):
    colour, raw, camera, settings, _ = synth.make("sphere", 24, 16)
    write_capture(tmp_path / "far", colour, raw * 3, camera, settings)
    with pytest.raises(CaptureError, match=r"depth\.exr: depth times RESHADE_DEPTH_MULTIPLIER spans"):
        load_capture(tmp_path / "far")
    # With the multiplier that brings it back (as for emulators' depth), it is accepted.
    write_capture(tmp_path / "mult", colour, raw * 3, camera, {**settings, "RESHADE_DEPTH_MULTIPLIER": 1 / 3})
    load_capture(tmp_path / "mult")


def test_depth_conventions_encode_known_values():
    z = np.array([[0.1, 1.0, 10.0, np.inf]])
    std, s = synth.encode_depth(z, 0.1, 100.0, "standard")
    assert np.allclose(std, [[0.0, 100 / 99.9 * 0.9, 100 / 99.9 * 0.99, 1.0]])
    rev, s = synth.encode_depth(z, 0.1, 100.0, "reversed")
    assert np.allclose(rev, 1 - std) and s["RESHADE_DEPTH_INPUT_IS_REVERSED"] == 1
    inf, _ = synth.encode_depth(z, 0.1, 100.0, "reversed-infinite")
    assert np.allclose(inf, [[1.0, 0.1, 0.01, 0.0]])


def test_references_keys_files_and_depth_precision_are_checked(tmp_path):
    import json
    import shutil
    src = REPO / "captures" / "open-sky"

    def copy(name):
        d = tmp_path / name
        shutil.copytree(src, d)
        return d
    d = copy("range")
    ao = read_image(d / "reference_ao.exr", CaptureError)
    write_exr(d / "reference_ao.exr", {"AO": np.where(ao.pixels[..., 0] >= 0, 3.0, -1.0).astype(np.float16)})
    with pytest.raises(CaptureError, match=r"reference_ao.exr: values from 3 to 3; a ao reference holds \[0, 1\]"):
        load_capture(d)
    d = copy("key")
    meta = json.loads((d / "capture.json").read_text())
    meta["references"]["ao"]["radious"] = 1.0
    (d / "capture.json").write_text(json.dumps(meta))
    with pytest.raises(CaptureError, match="references.ao.radious is not a known key"):
        load_capture(d)
    d = copy("link")
    (d / "reference_ao.exr").unlink()
    (d / "reference_ao.exr").symlink_to(src / "reference_ao.exr")
    with pytest.raises(CaptureError, match="a symbolic link"):
        load_capture(d)
    d = copy("half")
    z = read_image(d / "depth.exr", CaptureError).pixels[..., 0]
    write_exr(d / "depth.exr", {"Z": z.astype(np.float16)})
    with pytest.raises(CaptureError, match="half channels; depth must be 32-bit float"):
        load_capture(d)
