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


def ao_noise(ao: np.ndarray, reference: np.ndarray, sigma: np.ndarray, z: np.ndarray) -> float | None:
    """The AO error's fine detail against the reference's own Monte Carlo noise: the RMS of the error less its
    Gaussian blur (sigma 3 px), over the pixels whose 7 x 7 neighbourhood is defined and lies on one surface
    (view depth `z` within 2 % of its own) and blurred over those alone, divided by the RMS
    of the reference's per-pixel standard error `sigma` there. What the blur keeps is bias; what it removes is
    noise and patterns a few pixels wide (the slice pass's, after its denoiser; surface edges are left out).
    About 1 for an estimate as noisy as the reference; None where no pixel qualifies."""
    import cv2
    valid = reference >= 0
    box = np.ones((7, 7), np.uint8)
    z = np.where(np.isfinite(z), z, 1e30).astype(np.float32)
    smooth = (cv2.dilate(z, box) - cv2.erode(z, box)) < 0.02 * z
    m = smooth & (cv2.erode(valid.astype(np.uint8), box) > 0)
    if not m.any():
        return None
    # blurred over those pixels alone, so that errors at edges (and what the reference leaves undefined) stay out
    e = np.where(m, ao - reference, 0).astype(np.float32)
    w = m.astype(np.float32)
    fine = e - cv2.GaussianBlur(e, (0, 0), 3) / np.maximum(cv2.GaussianBlur(w, (0, 0), 3), 1e-6)
    ref_noise = float(np.sqrt((sigma[m].astype(np.float64) ** 2).mean()))
    return float(np.sqrt((fine[m].astype(np.float64) ** 2).mean()) / max(ref_noise, 1e-6))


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
