"""Stratified cosine-weighted directions and the standard errors of their means: what the Mitsuba renderer
(render.py), the Embree cross-check (crosscheck.py) and the analytic ray caster's AO (synth.py) share, so that
all estimate the same quantities the same way while tracing with different engines, seeds and numbers of
strata.

Direction k of spp = g^2 lies in cell (k // g, k % g) of a jittered grid over the unit square, mapped to a
cosine-weighted direction (Malley's method: uniform on the disc, projected up to the hemisphere). The
standard error of a stratified mean is estimated by collapsing pairs of neighbouring strata, (k, k + 1) for
even k % g: Var = sum over pairs (x_a - x_b)^2 / spp^2 (Cochran, Sampling Techniques, 3rd ed., 5A.12). It is
slightly conservative; the test suite checks it against the difference of two seeds.
"""
from __future__ import annotations

import math

import numpy as np

from ..errors import CaptureError


def tangent_frame(n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents completing each unit normal of (M, 3) to an orthonormal frame."""
    helper = np.where(np.abs(n[:, :1]) < 0.9, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
    t1 = np.cross(n, helper)
    t1 /= np.linalg.norm(t1, axis=-1, keepdims=True)
    return t1, np.cross(n, t1)


def grid_side(spp: int) -> int:
    """g with g^2 = spp and g even (strata are paired), or a CaptureError."""
    g = int(math.isqrt(spp)) if spp > 0 else 0
    if g < 2 or g * g != spp or g % 2:
        raise CaptureError(f"--spp must be the square of an even number (stratified directions in pairs of "
                           f"strata, e.g. 64, 256, 1024), got {spp}")
    return g


class CosineStrata:
    """The stratified cosine-weighted directions around unit normals N (M, 3), spp = g^2 of them (g even where
    a StratifiedMean estimates their standard error)."""

    def __init__(self, normals: np.ndarray, spp: int, rng: np.random.Generator):
        self.g = math.isqrt(spp) if spp > 0 else 0
        if self.g < 1 or self.g * self.g != spp:
            raise CaptureError(f"{spp} directions: stratified directions need a square number")
        self.spp = spp
        self.rng = rng
        self.n = normals
        self.t1, self.t2 = tangent_frame(normals)

    def cell(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Jittered coordinates (u1, u2) in grid cell k, one pair per normal."""
        i, j = divmod(k, self.g)
        m = len(self.n)
        return (i + self.rng.random(m)) / self.g, (j + self.rng.random(m)) / self.g

    def direction(self, k: int) -> np.ndarray:
        u1, u2 = self.cell(k)
        r, phi = np.sqrt(u1), 2 * np.pi * u2
        return ((r * np.cos(phi))[:, None] * self.t1 + (r * np.sin(phi))[:, None] * self.t2
                + np.sqrt(1 - u1)[:, None] * self.n)

    def first_of_pair(self, k: int) -> bool:
        return (k % self.g) % 2 == 0


class StratifiedMean:
    """Running mean of one estimate per direction, with its collapsed-strata standard error."""

    def __init__(self, strata: CosineStrata):
        grid_side(strata.spp)  # strata in pairs
        self.strata = strata
        self.sum = self.pair = self.prev = None

    def add(self, k: int, x: np.ndarray) -> None:
        if self.sum is None:
            self.sum, self.pair = np.zeros_like(x, float), np.zeros_like(x, float)
        self.sum += x
        if self.strata.first_of_pair(k):
            self.prev = x
        else:
            self.pair += (x - self.prev) ** 2

    @property
    def mean(self) -> np.ndarray:
        return self.sum / self.strata.spp

    @property
    def sigma(self) -> np.ndarray:
        return np.sqrt(self.pair) / self.strata.spp
