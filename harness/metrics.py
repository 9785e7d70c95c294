"""Error metrics against references. A reference value of -1 means "no reference at this pixel" (sky,
pixels the reference did not sample); those pixels are left out."""
from __future__ import annotations

import numpy as np


def ao_errors(ao: np.ndarray, reference: np.ndarray) -> dict[str, float | None]:
    """Mean absolute error and RMSE of AO over the pixels the reference defines."""
    mask = reference >= 0
    if not mask.any():
        return {"ao_mae": None, "ao_rmse": None}
    d = ao[mask].astype(np.float64) - reference[mask]
    return {"ao_mae": float(np.abs(d).mean()), "ao_rmse": float(np.sqrt((d * d).mean()))}


def relative_errors(value: np.ndarray, reference: np.ndarray) -> dict[str, float | None]:
    """Relative RMSE and relative mean bias of indirect light (rgb) against a reference, over the pixels
    where the reference is defined (its first channel >= 0)."""
    mask = reference[..., 0] >= 0
    if not mask.any():
        return {"gi_rel_rmse": None, "gi_bias": None}
    v, r = value[mask].astype(np.float64), reference[mask].astype(np.float64)
    scale = max(float(np.abs(r).mean()), 1e-12)
    return {"gi_rel_rmse": float(np.sqrt(((v - r) ** 2).mean()) / scale),
            "gi_bias": float((v - r).mean() / scale)}


def flip(reference_linear: np.ndarray, test_linear: np.ndarray) -> float:
    """Mean HDR-FLIP (NVIDIA's perceptual difference, Andersson et al. 2020, 2021) of two linear images."""
    import flip_evaluator
    ref = np.ascontiguousarray(np.maximum(reference_linear[..., :3], 0), np.float32)
    test = np.ascontiguousarray(np.maximum(np.nan_to_num(test_linear[..., :3]), 0), np.float32)
    return float(flip_evaluator.evaluate(ref, test, "HDR")[1])


def ssim(reference: np.ndarray, test: np.ndarray) -> float:
    """SSIM with OpenCV contrib on 8-bit data: its constants assume a 0-255 range, and float data in [0, 1]
    would return 1 whatever the images are."""
    import cv2
    def to8(a):
        return np.ascontiguousarray(np.clip(np.rint(np.clip(a[..., :3], 0, 1) * 255), 0, 255).astype(np.uint8))
    score = cv2.quality.QualitySSIM_compute(to8(reference), to8(test))[0]
    return float(np.mean(score[:3]))
