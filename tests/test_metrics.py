"""The error metrics on images with known answers."""
from __future__ import annotations

import numpy as np
import pytest

from harness.metrics import ao_errors, ao_noise

H, W = 120, 160


def _plane():
    ref = np.full((H, W), 0.7, np.float32)
    return ref, np.full((H, W), 0.02, np.float32), np.full((H, W), 5.0, np.float32)


def test_white_noise_as_large_as_the_references_reads_one():
    ref, sigma, z = _plane()
    ao = ref + np.random.default_rng(1).normal(0, 0.02, (H, W)).astype(np.float32)
    assert ao_noise(ao, ref, sigma, z) == pytest.approx(1.0, abs=0.05)
    assert ao_errors(ao, ref)["ao_rmse"] == pytest.approx(0.02, rel=0.05)


def test_bias_is_not_noise_but_stripes_are():
    ref, sigma, z = _plane()
    y, x = np.mgrid[0:H, 0:W].astype(np.float32)
    ramp = ref + 0.1 * x / W  # a smooth bias: the blur keeps it
    assert ao_noise(ramp, ref, sigma, z) < 0.05
    # diagonal stripes 5.2 px apart, amplitude 0.02: RMS 0.02 / sqrt(2), nearly all of it above the blur
    stripes = ref + 0.02 * np.sin(2 * np.pi * 0.135 * (x + y))
    assert ao_noise(stripes, ref, sigma, z) == pytest.approx(0.707, abs=0.06)


def test_surface_edges_and_undefined_pixels_are_left_out():
    ref, sigma, z = _plane()
    z[:, W // 2:] = 20.0  # a depth edge down the middle
    ao = ref.copy()
    ao[:, W // 2 - 2:W // 2 + 2] += 0.3  # a wrong edge, not noise
    assert ao_noise(ao, ref, sigma, z) < 0.05
    ref[:] = -1.0  # no reference anywhere (sky)
    assert ao_noise(ao, ref, sigma, z) is None
