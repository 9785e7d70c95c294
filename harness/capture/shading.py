"""The radiance a game presents at a surface, before any screen-space pass: a sun (a directional light with
shadows), point lights (lamps, with shadows) and an ambient term (unoccluded, or darkened by the game's own AO),
times the albedo, plus emission. The Mitsuba renderer (render.py)
shades the capture's colour and every indirect hit with it, and the Embree cross-check (crosscheck.py) its
own hits, each with its own tracer's shadow rays."""
from __future__ import annotations

from collections.abc import Callable

import numpy as np


def presented(scene: dict, visible: Callable[..., np.ndarray], points: np.ndarray, normals: np.ndarray,
              albedo: np.ndarray, emission, ambient_scale: np.ndarray | None = None) -> np.ndarray:
    """albedo (sun N.L / pi + lamps + ambient) + emission at `points` (M, 3) with unit `normals` facing the
    viewer. The sun counts where `visible(origins, directions)` finds no occluder between a point (pushed 1e-4
    along its normal) and the sun; each point light (intensity I at distance r) adds I N.L / (pi r^2) where
    `visible(origins, directions, maxt)` finds none before it. `ambient_scale` (M,), where given, darkens the
    ambient term per point (the game's own AO). `scene` is a scene description (scene.load_scene)."""
    L = np.asarray(scene["sun_direction"])
    E = np.asarray(scene["sun_irradiance"])
    A = np.asarray(scene["ambient"])
    origins = points + normals * 1e-4
    ndl = np.clip(normals @ L, 0, None)
    lit = (ndl > 0) & (E.max() > 0)
    vis = np.zeros(len(points), bool)
    if lit.any():
        vis[lit] = visible(origins[lit], np.broadcast_to(L, (lit.sum(), 3)).copy())
    irradiance = E * (ndl * vis)[:, None]
    for lamp in scene.get("lights", []):
        v = np.asarray(lamp["position"]) - points
        r = np.linalg.norm(v, axis=-1)
        w = v / np.maximum(r, 1e-12)[:, None]
        ndl = np.clip((normals * w).sum(-1), 0, None)
        lit = ndl > 0
        vis = np.zeros(len(points), bool)
        if lit.any():
            vis[lit] = visible(origins[lit], w[lit], r[lit] * (1 - 1e-4))
        irradiance = irradiance + np.asarray(lamp["intensity"]) * (ndl * vis / np.maximum(r * r, 1e-12))[:, None]
    ambient = A if ambient_scale is None else A * ambient_scale[:, None]
    return albedo * (irradiance / np.pi + ambient) + emission
