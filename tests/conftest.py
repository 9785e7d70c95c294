"""Shared fixtures. One Vulkan device for the whole session, with the Khronos validation layer on: every
test that uses it fails if the layer reported anything while it ran."""
from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from harness.capture import Capture, synth
from harness.gpu import Device, validation_available

REPO = Path(__file__).resolve().parent.parent
# Every Vulkan device the tests open, inside bench, stress and regress too, runs under the validation layer,
# and closing one on which it reported anything fails.
os.environ["SSILVB_VALIDATION"] = "strict"


@pytest.fixture(scope="session")
def device():
    assert validation_available(), "the tests need the Khronos validation layer (vulkan-validationlayers)"
    dev = Device("auto", validation=True)
    yield dev
    dev.close()


@pytest.fixture
def gpu(device):
    """The session device; asserts the validation layer stayed silent during the test."""
    before = len(device.messages)
    yield device
    new = device.messages[before:]
    assert not new, "validation layer reported:\n" + "\n".join(new[:5])


def synthetic_capture(scene: str, width: int, height: int, fov: float = 60.0, convention: str = "standard",
                      near: float = 0.1, far: float = 100.0):
    """An in-memory capture of an analytic scene, and its exact ray-cast hit."""
    colour, raw, camera, settings, hit = synth.make(scene, width, height, fov, convention, near, far)
    cap = Capture(f"{scene}-{convention}", Path("<memory>"), width, height, camera, settings, "srgb",
                  colour, raw)
    return cap, hit


def angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    return np.degrees(np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1)))
