"""The radiance a game presents at a surface, before any screen-space pass: a sun (a directional light with
shadows) and an unoccluded ambient term, times the albedo, plus emission. The Mitsuba renderer (render.py)
shades the capture's colour and every indirect hit with it, and the Embree cross-check (crosscheck.py) its
own hits, each with its own tracer's shadow rays."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np


def presented(scene: dict, visible: Callable[[np.ndarray, np.ndarray], np.ndarray], points: np.ndarray,
              normals: np.ndarray, albedo: np.ndarray, emission) -> np.ndarray:
    """albedo (sun N.L / pi + ambient) + emission at `points` (M, 3) with unit `normals` facing the viewer;
    the sun counts where `visible(origins, directions)` finds no occluder between a point (pushed 1e-4 along
    its normal) and the sun. `scene` is a scene description (scene.load_scene)."""
    L = np.asarray(scene["sun_direction"])
    E = np.asarray(scene["sun_irradiance"])
    A = np.asarray(scene["ambient"])
    ndl = np.clip(normals @ L, 0, None)
    lit = ndl > 0
    vis = np.zeros(len(points), bool)
    if lit.any():
        vis[lit] = visible(points[lit] + normals[lit] * 1e-4, np.broadcast_to(L, (lit.sum(), 3)).copy())
    return albedo * (E * (ndl * vis)[:, None] / np.pi + A) + emission
