"""`ssilvb capture bounce`: the one bounce split by where its first hit lies, on scenes whose answer is known
(a lamp the frame shows, the same lamp hidden behind a card, the same lamp beyond the screen's edge), its
total against the rendered reference, and the record it keeps in capture.json."""
from __future__ import annotations

import copy
import json

import pytest

from harness.bench import _errors
from harness.capture import load_capture
from harness.capture.bounce import bounce, record
from harness.capture.render import render
from harness.errors import CaptureError

# The only light: an emissive slab 0.5 above the camera, its underside towards the floor and the camera; the
# floor presents no light of its own (no sun, no ambient), so every pixel's bounce comes from the slab.
SLAB = {
    "description": "an emissive slab above a dark floor",
    "camera": {"fov_y_degrees": 60.0, "near": 0.1, "far": 100.0}, "depth": "reversed", "colour_encoding": "linear",
    "sun": {"direction": [0.0, 1.0, 0.0], "irradiance": [0.0, 0.0, 0.0]}, "ambient": [0.0, 0.0, 0.0],
    "ao_radius": 1.0,
    "objects": [
        {"type": "plane", "normal": [0, 1, 0], "offset": -1.0, "albedo": [0.5, 0.5, 0.5]},
        {"type": "box", "lo": [-0.5, 0.5, 3.0], "hi": [0.5, 0.51, 4.0], "emission": [4.0, 4.0, 4.0]},
    ],
}
# A dark card between the camera and the slab's underside: lines from the camera to it cross y = 0.25 at
# z 1.5 to 2 within |x| < 0.25; floor points beyond z = 4 still see the slab past it.
CARD = {"type": "box", "lo": [-1.0, 0.25, 1.3], "hi": [1.0, 0.26, 2.2], "albedo": [0.5, 0.5, 0.5]}


def _capture(tmp_path, name, scene):
    path = tmp_path / f"{name}.json"
    path.write_text(json.dumps(scene))
    out = render(path, 32, 18, spp=16, out=tmp_path / name, progress=None)
    return out, path


def _split(tmp_path, name, scene):
    folder, path = _capture(tmp_path, name, scene)
    return bounce(folder, path, spp=64, stride=1), folder


def test_a_lamp_the_frame_shows_is_all_visible(tmp_path):
    b, _ = _split(tmp_path, "shown", SLAB)
    # All but the slab's 1 cm sides (and the back one, which the camera cannot see) is its underside.
    assert b.shares["visible"] > 0.97 and b.shares["hidden"] < 0.03 and b.shares["offscreen"] == 0
    assert abs(sum(b.shares.values()) - 1) < 1e-9
    assert abs(b.total - b.reference) < 0.1 * b.reference  # the same bounce as the rendered reference


def test_a_lamp_behind_a_card_is_hidden(tmp_path):
    scene = copy.deepcopy(SLAB)
    scene["objects"].append(CARD)
    b, _ = _split(tmp_path, "card", scene)
    assert b.shares["hidden"] > 0.9 and b.shares["visible"] < 0.1 and b.shares["offscreen"] < 1e-9


def test_a_lamp_beyond_the_screen_edge_is_off_screen(tmp_path):
    scene = copy.deepcopy(SLAB)
    # x from 3.5 to 6.5 at z 3 to 4: the frustum's edge is at x = 1.03 z, so the slab is off screen but for
    # a corner sliver (x < 4.1 at z 4)
    scene["objects"][1].update(lo=[3.5, 0.5, 3.0], hi=[6.5, 0.51, 4.0])
    b, _ = _split(tmp_path, "aside", scene)
    assert b.shares["offscreen"] > 0.6 and b.shares["hidden"] < 0.05


def test_the_record_and_the_bench_bias_against_it(tmp_path):
    b, folder = _split(tmp_path, "shown", SLAB)
    b.shares = {"visible": 0.5, "hidden": 0.1, "offscreen": 0.4}
    record(folder, b)
    cap = load_capture(folder)
    assert cap.reference_info["indirect"]["sources"]["visible"] == 0.5

    class Result:  # half the reference's bounce, no AO: gi_bias -0.5, which is the visible share's bound
        outputs = {}

        def result(self, name):
            return 0.5 * cap.references["indirect"] if name == "indirect" else None
    err = _errors(cap, Result())
    assert err["gi_bias"] == pytest.approx(-0.5, abs=1e-6)
    assert err["gi_bias_visible"] == pytest.approx(0.0, abs=1e-6)


def test_bad_records_are_refused_and_nothing_is_written(tmp_path):
    folder, _ = _capture(tmp_path, "shown", SLAB)
    before = (folder / "capture.json").read_bytes()
    meta = json.loads(before)
    meta["references"]["indirect"]["sources"] = {"visible": 1.5, "hidden": 0, "offscreen": 0, "rays": 1, "stride": 1}
    (folder / "capture.json").write_text(json.dumps(meta))
    with pytest.raises(CaptureError, match="capture.json: references.indirect.sources must be"):
        load_capture(folder)
    (folder / "capture.json").write_bytes(before)
    b = bounce(folder, tmp_path / "shown.json", spp=4, stride=4)
    b.shares["visible"] = float("nan")
    with pytest.raises(CaptureError, match="sources must be"):
        record(folder, b)
    assert (folder / "capture.json").read_bytes() == before


def test_a_capture_without_its_scene_is_refused(tmp_path):
    folder, _ = _capture(tmp_path, "shown", SLAB)
    with pytest.raises(CaptureError, match="missing.json"):
        bounce(folder, tmp_path / "missing.json")


def test_the_plot_from_recorded_shares_and_bench_records(tmp_path, capsys):
    from harness.cli import main
    b, folder = _split(tmp_path, "shown", SLAB)
    record(folder, b)
    recs = tmp_path / "bench.json"
    recs.write_text(json.dumps([{"capture": "shown", "config": "medium", "error": {"gi_bias": -0.4}}]))
    png = tmp_path / "bounce.png"
    assert main(["capture", "bounce", "--recorded", str(folder), "--plot", str(png), "--bench", str(recs),
                 "--configs", "medium"]) == 0
    assert png.read_bytes()[:4] == b"\x89PNG" and "visible 0.99" in capsys.readouterr().out
    # a configuration the records lack, and records that are not bench records, name the problem
    assert main(["capture", "bounce", "--recorded", str(folder), "--plot", str(png), "--bench", str(recs),
                 "--configs", "ultra"]) != 0
    assert "ultra: not in" in capsys.readouterr().err
    recs.write_text("{}")
    assert main(["capture", "bounce", "--recorded", str(folder), "--plot", str(png), "--bench", str(recs)]) != 0
    assert "not bench records" in capsys.readouterr().err
    fresh, _ = _capture(tmp_path, "unrecorded", SLAB)
    assert main(["capture", "bounce", "--recorded", str(fresh)]) != 0
    assert "records no bounce sources" in capsys.readouterr().err
