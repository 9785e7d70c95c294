"""The package users install: its layout, and the effect compiling from the unpacked tree alone."""
from __future__ import annotations

import zipfile

import numpy as np

from harness import fx
from harness.capture import synth
from harness.package import build
from harness.preset import read_preset
from harness.run import compile_effect, run_effect


def test_package_layout_and_unpacked_effect(tmp_path, gpu):
    z = build(tmp_path / "dist")
    names = set(zipfile.ZipFile(z).namelist())
    assert {"Shaders/SSILVB.fx", "Shaders/SSILVB/Slices.fxh", "README.txt", "LICENSE.txt",
            "Presets/quality/high-half.ini", "Presets/README.md"} <= names
    assert not any(n.startswith(("harness/", "tests/", "Shaders/baselines")) for n in names)
    root = tmp_path / "unpacked"
    zipfile.ZipFile(z).extractall(root)
    effect = root / "Shaders" / "SSILVB.fx"
    # Only the unpacked tree on the include path: a header missing from the package would fail here.
    c = compile_effect(effect, 64, 36, fx.reshade_macros(64, 36), include_dirs=[])
    assert [p.name for p in c.effect.technique().passes][0] == "ViewDepth"
    cap = synth.capture("demo-room", 64, 36, ao_radius=None)
    res = run_effect(cap, effect, root / "Presets" / "quality" / "high-half.ini", device=gpu, repeat=1, warmup=0)
    assert np.isfinite(res.outputs["final"]).all()
    for ini in (root / "Presets").rglob("*.ini"):
        read_preset(ini)
    readme = (root / "README.txt").read_text()
    for host in ("ReShade", "GShade", "vkBasalt"):
        assert host in readme
    # The camera and range controls are named as the overlay labels them (their ui_label in SSILVB.fx).
    for name in ("SSILVB_FovInput", "SSILVB_NearExclude", "SSILVB_FadeStart"):
        label = c.effect.uniforms[name].annotations["ui_label"]
        assert label in readme, label
    for text in ("ENABLE_VKBASALT=1", "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE", "Troubleshooting"):
        assert text in readme, text
