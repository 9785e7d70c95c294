"""Analytic captures: scenes of planes and spheres ray-cast exactly through pixel centres (as a rasterizer
samples them), with the hardware depth of every convention a game may use. The tests use them because their
view depth and normals are known in closed form; `python -m harness.capture.synth DIR` writes the bundled
demo capture.

Camera: at the origin looking along +z, x right, y up (the effect's view space); pixel (i, j) has screen
coordinate uv = ((i + 0.5) / W, (j + 0.5) / H) with v down.
"""
from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import to_srgb
from .format import Capture, write_capture
from .scene import CONVENTIONS, SCENES, Box, Plane
from .scene import unit as _unit
from .strata import CosineStrata


@dataclass
class Hit:
    z: np.ndarray        # (H, W) view z; inf where the ray hits nothing (sky)
    normal: np.ndarray   # (H, W, 3) unit normal facing the camera; 0 for sky
    albedo: np.ndarray   # (H, W, 3)
    position: np.ndarray  # (H, W, 3)
    object: np.ndarray    # (H, W) index of the object hit; -1 for sky


def rays(width: int, height: int, fov_y_degrees: float) -> np.ndarray:
    """Ray directions with z = 1 through every pixel centre, so that ray parameter t is view z."""
    ty = math.tan(math.radians(fov_y_degrees) / 2)
    tx = ty * width / height
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    x = (u * 2 - 1) * tx
    y = (1 - v * 2) * ty
    d = np.empty((height, width, 3))
    d[..., 0] = x[None, :]
    d[..., 1] = y[:, None]
    d[..., 2] = 1.0
    return d


def intersect(objects: list, origins: np.ndarray, dirs: np.ndarray):
    """Nearest hit along rays origins + t dirs (t > 1e-6): (t, normal, object index); t = inf on a miss."""
    shape = dirs.shape[:-1]
    origins = np.broadcast_to(origins, dirs.shape)
    best = np.full(shape, np.inf)
    normal = np.zeros(dirs.shape)
    index = np.full(shape, -1)
    eps = 1e-6
    for k, obj in enumerate(objects):
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            if isinstance(obj, Plane):
                n = np.asarray(obj.normal, float)
                denom = dirs @ n
                t = np.where(np.abs(denom) > 1e-12, (obj.offset - origins @ n) / denom, np.inf)
                nrm = np.broadcast_to(n, dirs.shape)
            elif isinstance(obj, Box):
                lo, hi = np.asarray(obj.lo, float), np.asarray(obj.hi, float)
                inv = 1.0 / dirs
                t0, t1 = (lo - origins) * inv, (hi - origins) * inv
                tmin = np.where(np.isnan(t0), -np.inf, np.minimum(t0, t1))
                tmax = np.where(np.isnan(t0), np.inf, np.maximum(t0, t1))
                enter, leave = tmin.max(axis=-1), tmax.min(axis=-1)
                axis = tmin.argmax(axis=-1)
                t = np.where((enter <= leave) & (leave > eps), np.where(enter > eps, enter, leave), np.inf)
                nrm = np.zeros(dirs.shape)
                sgn = -np.sign(np.take_along_axis(dirs, axis[..., None], axis=-1))
                np.put_along_axis(nrm, axis[..., None], sgn, axis=-1)
            else:
                c = np.asarray(obj.centre, float)
                oc = c - origins
                b = np.einsum("...k,...k->...", dirs, oc)
                a = np.einsum("...k,...k->...", dirs, dirs)
                disc = b * b - a * (np.einsum("...k,...k->...", oc, oc) - obj.radius ** 2)
                root = np.sqrt(np.maximum(disc, 0))
                t = np.where(disc >= 0, np.where((b - root) / a > eps, (b - root) / a, (b + root) / a), np.inf)
                nrm = (origins + dirs * t[..., None] - c) / obj.radius
        t = np.where(t > eps, t, np.inf)
        closer = t < best
        best = np.where(closer, t, best)
        normal = np.where(closer[..., None], nrm, normal)
        index = np.where(closer, k, index)
    return best, normal, index


def raycast(objects: list, width: int, height: int, fov_y_degrees: float) -> Hit:
    d = rays(width, height, fov_y_degrees)
    best, normal, index = intersect(objects, np.zeros(3), d)
    albedo = np.zeros(d.shape)
    for k, obj in enumerate(objects):
        albedo[index == k] = obj.albedo
    # Normals face the camera (a plane seen from behind flips).
    pos = d * np.where(np.isfinite(best), best, 0)[..., None]
    flip = np.einsum("hwk,hwk->hw", normal, pos) > 0
    normal = np.where(flip[..., None], -normal, normal)
    return Hit(best, normal, albedo, pos, index)


def ambient_occlusion(objects: list, points: np.ndarray, normals: np.ndarray, radius: float,
                      strata: int = 16, seed: int = 1) -> np.ndarray:
    """Reference AO: cosine-weighted visibility within `radius` at each point (M, 3), by ray casting the
    exact scene in strata x strata stratified, jittered directions per point (strata.CosineStrata, the
    renderer's sampler)."""
    n = normals / np.linalg.norm(normals, axis=-1, keepdims=True)
    dirs = CosineStrata(n, strata * strata, np.random.default_rng(seed))
    origins = points + n * 1e-5
    unoccluded = np.zeros(len(n))
    for k in range(dirs.spp):
        t, _, _ = intersect(objects, origins, dirs.direction(k))
        unoccluded += t >= radius
    return unoccluded / dirs.spp


# -------------------------------------------------------------------------------------------------------------
# Depth conventions

def encode_depth(z: np.ndarray, near: float, far: float, convention: str) -> tuple[np.ndarray, dict]:
    """Hardware depth (float32) of view z under `convention`, and the ReShade settings that decode it.
    Standard: f/(f-n)(1-n/z); reversed: 1 - standard; reversed infinite: n/z; logarithmic: ReShade's
    curve, raw = ln(1 + 0.01 d) / ln(1.01) applied to standard depth d; upside down: standard, rows flipped."""
    if convention not in CONVENTIONS:
        raise CaptureError(f"unknown depth convention {convention!r} ({', '.join(CONVENTIONS)})")
    z = np.asarray(z, float)
    sky = ~np.isfinite(z) | (z >= far)  # beyond the far plane the rasterizer clips: the background shows
    zz = np.where(sky, far, np.maximum(z, near))
    standard = np.where(sky, 1.0, far / (far - near) * (1.0 - near / zz))
    settings = {"RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN": 0, "RESHADE_DEPTH_INPUT_IS_REVERSED": 0,
                "RESHADE_DEPTH_INPUT_IS_LOGARITHMIC": 0, "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE": far / near}
    if convention == "standard":
        raw = standard
    elif convention == "reversed":
        raw = np.where(sky, 0.0, near * (far - zz) / (zz * (far - near)))
        settings["RESHADE_DEPTH_INPUT_IS_REVERSED"] = 1
    elif convention == "reversed-infinite":
        # No far plane: ReShade's linearisation then needs a large F; z/(n F) is its relative error.
        raw = np.where(sky, 0.0, near / zz)
        settings["RESHADE_DEPTH_INPUT_IS_REVERSED"] = 1
        settings["RESHADE_DEPTH_LINEARIZATION_FAR_PLANE"] = 1e7
    elif convention == "logarithmic":
        raw = np.log1p(0.01 * standard) / math.log(1.01)
        settings["RESHADE_DEPTH_INPUT_IS_LOGARITHMIC"] = 1
    else:
        raw = standard[::-1].copy()
        settings["RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN"] = 1
    return raw.astype(np.float32), settings


# -------------------------------------------------------------------------------------------------------------
# Scenes

def shade(hit: Hit, light_dir=(-0.4, 0.8, -0.45), ambient=(0.18, 0.2, 0.24), sun=(1.0, 0.95, 0.85),
          sky=(0.45, 0.6, 0.85)) -> np.ndarray:
    """A game-like colour: albedo * (sun * N.L + uniform ambient), sky colour where nothing is hit, then
    encoded to sRGB as an SDR back buffer holds it. No shadows: this is for looking at, not for reference."""
    l_dir = np.asarray(_unit(light_dir))
    ndl = np.clip(np.einsum("hwk,k->hw", hit.normal, l_dir), 0, None)
    lin = hit.albedo * (np.asarray(sun) * ndl[..., None] + np.asarray(ambient))
    lin = np.where(np.isfinite(hit.z)[..., None], lin, np.asarray(sky))
    return to_srgb(lin)


def make(scene: str, width: int, height: int, fov_y_degrees: float = 60.0, convention: str = "standard",
         near: float = 0.1, far: float = 100.0):
    """(colour, raw depth, camera, reshade_depth, hit) for a named scene."""
    if scene not in SCENES:
        raise CaptureError(f"unknown scene {scene!r} ({', '.join(SCENES)})")
    hit = raycast(SCENES[scene](), width, height, fov_y_degrees)
    raw, settings = encode_depth(hit.z, near, far, convention)
    camera = {"fov_y_degrees": fov_y_degrees, "near": near, "far": far}
    return shade(hit), raw, camera, settings, hit


def reference_ao(scene: str, hit: Hit, radius: float, strata: int = 16, stride: int = 1,
                 chunk: int = 4096) -> np.ndarray:
    """Ray-cast AO reference at every `stride`-th pixel (-1 elsewhere and on sky), strata^2 rays each."""
    out = np.full(hit.z.shape, -1.0, np.float32)
    ys, xs = np.mgrid[0:hit.z.shape[0]:stride, 0:hit.z.shape[1]:stride]
    keep = np.isfinite(hit.z[ys, xs])
    ys, xs = ys[keep], xs[keep]
    objects = SCENES[scene]()
    for i in range(0, len(ys), chunk):
        y, x = ys[i:i + chunk], xs[i:i + chunk]
        out[y, x] = ambient_occlusion(objects, hit.position[y, x], hit.normal[y, x], radius, strata, seed=i)
    return out


def capture(scene: str, width: int, height: int, fov_y_degrees: float = 60.0, convention: str = "reversed",
            near: float = 0.1, far: float = 100.0, ao_radius: float | None = 1.5, strata: int = 16,
            stride: int = 1) -> Capture:
    """An in-memory capture of an analytic scene, with its ray-cast AO reference when `ao_radius` is set."""
    colour, raw, camera, settings, hit = make(scene, width, height, fov_y_degrees, convention, near, far)
    refs, info = {}, {}
    if ao_radius:
        refs["ao"] = reference_ao(scene, hit, ao_radius, strata, stride)
        info["ao"] = {"radius": ao_radius, "rays": strata * strata}
    return Capture(scene, Path(f"<scene {scene}>"), width, height, camera, settings, "srgb", colour, raw,
                   f"analytic scene '{scene}'", refs, info)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description="Write an analytic capture.")
    ap.add_argument("out", help="capture folder to write")
    ap.add_argument("--scene", default="demo-room", choices=sorted(SCENES))
    ap.add_argument("--size", default="320x180")
    ap.add_argument("--fov", type=float, default=60.0)
    ap.add_argument("--convention", default="reversed", choices=CONVENTIONS)
    ap.add_argument("--ao-radius", type=float, default=1.5, help="radius of the AO reference (0: none)")
    ap.add_argument("--strata", type=int, default=16, help="AO reference rays per pixel: strata^2")
    ap.add_argument("--overwrite", action="store_true")
    a = ap.parse_args(argv)
    w, h = (int(x) for x in a.size.lower().split("x"))
    cap = capture(a.scene, w, h, a.fov, a.convention, ao_radius=a.ao_radius or None, strata=a.strata)
    refs = {k: (v, cap.reference_info[k]) for k, v in cap.references.items()}
    write_capture(a.out, cap.colour, cap.depth, cap.camera, cap.reshade_depth, "srgb",
                  f"analytic scene '{a.scene}', {a.convention} depth, AO reference by ray casting "
                  f"(harness.capture.synth)", a.overwrite, refs)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
