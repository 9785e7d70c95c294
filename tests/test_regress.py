"""`ssilvb regress`: the bundled captures match their goldens; a one-line change to the shader fails; a change
of the kind another driver makes (library acos for the fast one) passes; the report and --update work."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from harness import regress
from harness.capture import find_captures, load_capture
from harness.cli import main
from harness.errors import HarnessError
from harness.run import REPO

CAPS = [load_capture(f) for f in find_captures(REPO / "captures")]


def perturbed(tmp_path: Path, file: str, old: str, new: str) -> Path:
    d = tmp_path / "shaders"
    shutil.copytree(REPO / "shaders", d)
    p = d / file
    text = p.read_text()
    assert old in text
    p.write_text(text.replace(old, new, 1))
    return d / "SSILVB.fx"


def test_bundled_captures_match_their_goldens(tmp_path):
    rows = regress.regress(CAPS, report=tmp_path / "report", progress=lambda s: None)
    assert rows and all(r.ok for r in rows), [r for r in rows if not r.ok]
    assert {r.texture for r in rows} >= {"SSILVB_SlicesTex", "SSILVB_DenoisedTex", "final"}
    page = (tmp_path / "report" / "index.html").read_text()
    assert "REGRESSED" not in page and "error.png" in page
    assert (tmp_path / "report" / CAPS[0].name / "default" / "final.error.png").is_file()


def test_a_one_line_change_regresses(tmp_path):
    fx = perturbed(tmp_path, "SSILVB/Thickness.fxh", "_SSILVB_THICKNESS_GROWTH * z", "0.12 * z")  # every thickness
    rows = regress.regress(CAPS, fx, progress=lambda s: None)
    assert any(not r.ok and r.texture == "SSILVB_SlicesTex" for r in rows)
    assert main(["regress", "--effect", str(fx)]) == 1


def test_another_drivers_arithmetic_does_not(tmp_path):
    fx = perturbed(tmp_path, "SSILVB/Sampling.fxh",
                   "    float a = abs(x);\n    float r = (((-0.0187293 * a + 0.0742610) * a - 0.2121144) * a + "
                   "1.5707288) * sqrt(1.0 - a);\n    return x >= 0.0 ? r : SSILVB_PI - r;",
                   "    return acos(clamp(x, -1.0, 1.0));")
    rows = regress.regress(CAPS, fx, progress=lambda s: None)
    assert all(r.ok for r in rows)
    assert max(r.mean for r in rows) > 0  # it did change something


def test_update_is_the_only_writer(tmp_path):
    goldens = tmp_path / "goldens"
    with pytest.raises(HarnessError, match="no goldens"):
        regress.regress(CAPS[:1], goldens=goldens, progress=lambda s: None)
    assert not goldens.exists()
    regress.regress(CAPS[:1], goldens=goldens, update=True, progress=lambda s: None)
    assert (goldens / CAPS[0].name / "default" / "golden.json").is_file()
    assert all(r.ok for r in regress.regress(CAPS[:1], goldens=goldens, progress=lambda s: None))


def test_the_plan_follows_the_goldens():
    """A comparison takes, per capture, the configurations its goldens hold (so `regress captures/pole` works);
    making goldens attaches the other quality presets to the first capture by name."""
    caps = {c.name: c for c in (load_capture(REPO / "captures" / n) for n in ("pole", "border-light"))}
    compared = {(c.name, n) for c, n, _ in regress.plan([caps["pole"]], regress.GOLDENS)}
    assert compared == {("pole", "default")}
    compared = {n for c, n, _ in regress.plan([caps["border-light"]], regress.GOLDENS)}
    assert compared == {"default", "low", "high", "ultra"}
    made = {(c.name, n) for c, n, _ in regress.plan([caps["pole"], caps["border-light"]])}
    assert made == {("pole", "default"), ("border-light", "default"), ("border-light", "low"),
                    ("border-light", "high"), ("border-light", "ultra")}
    assert main(["regress", str(REPO / "captures" / "pole")]) == 0


def test_update_refuses_an_effect_from_outside_the_repository(tmp_path, capsys):
    fx = perturbed(tmp_path, "SSILVB/Thickness.fxh", "_SSILVB_THICKNESS_GROWTH * z", "0.12 * z")  # every thickness
    goldens = tmp_path / "goldens"
    args = ["regress", str(REPO / "captures" / "groove"), "--effect", str(fx), "--goldens", str(goldens), "--update"]
    assert main(args) == 2
    assert "outside this repository" in capsys.readouterr().err and not goldens.exists()
    assert main([*args, "--force"]) == 0 and (goldens / "groove" / "default" / "golden.json").is_file()
