"""The README's AO comparisons (`python -m harness.preview --ao-errors`): on a bundled capture, textures whose AO is
the reference, the reference plus 0.05 and the reference minus 0.02 give the panels their colours say."""
from __future__ import annotations

import subprocess
import sys

import numpy as np

from harness.capture import load_capture
from harness.io import read_image, write_image
from harness.preview import AO_ERROR_FULL, AO_GAIN_FULL
from harness.run import REPO


def test_ao_error_panels(tmp_path):
    folder = REPO / "captures" / "pole"
    ref = load_capture(folder).references["ao"]
    surface = ref >= 0
    h, w = ref.shape
    paths = []
    for name, delta in (("exact", 0.0), ("bright", 0.05), ("dark", -0.02)):
        ao = np.where(surface, ref + delta, 0.0).astype(np.float32)
        paths.append(tmp_path / f"{name}.exr")
        write_image(paths[-1], np.stack([np.zeros_like(ao)] * 3 + [ao], axis=-1))  # AO in alpha, as the effect
    out = tmp_path / "row.png"
    run = subprocess.run([sys.executable, "-m", "harness.preview", "--ao-errors", str(folder), str(out),
                          *map(str, paths)], capture_output=True, text=True, cwd=REPO)
    assert run.returncode == 0, run.stderr
    img = read_image(out).pixels[..., :3]
    assert img.shape == (h, 6 * w + 5 * 4, 3)  # reference, three errors, two comparisons with the first
    panels = [img[:, i * (w + 4):i * (w + 4) + w][surface] for i in range(6)]
    np.testing.assert_allclose(panels[0][:, 0], ref[surface], atol=1 / 255)
    np.testing.assert_allclose(panels[1], 1.0, atol=1 / 255)  # no error: white
    bright = 1 - 0.05 / AO_ERROR_FULL  # too bright: red, green and blue taken away
    np.testing.assert_allclose(panels[2], np.broadcast_to([1, bright, bright], panels[2].shape), atol=1 / 255)
    dark = 1 - 0.02 / AO_ERROR_FULL  # too dark: blue
    np.testing.assert_allclose(panels[3], np.broadcast_to([dark, dark, 1], panels[3].shape), atol=1 / 255)
    # both further from the reference than the first, which is exact: magenta, full at 0.03
    further = 1 - min(0.05 / AO_GAIN_FULL, 1), 1 - 0.02 / AO_GAIN_FULL
    for panel, g in zip(panels[4:], further, strict=True):
        np.testing.assert_allclose(panel, np.broadcast_to([1, g, 1], panel.shape), atol=1 / 255)


def test_ao_error_panels_refuse_a_texture_of_another_size(tmp_path):
    write_image(tmp_path / "small.exr", np.zeros((9, 16, 4), np.float32))
    run = subprocess.run([sys.executable, "-m", "harness.preview", "--ao-errors", str(REPO / "captures" / "pole"),
                          str(tmp_path / "row.png"), str(tmp_path / "small.exr")], capture_output=True, text=True,
                         cwd=REPO)
    assert run.returncode != 0 and "small.exr: 16 x 9" in run.stderr and not (tmp_path / "row.png").exists()
