"""`ssilvb capture crosscheck CAPTURE`: recompute a rendered capture's AO and indirect references with a second,
independent ray tracer (Embree 4, through the `embreex` binding) and test that the two agree within their noise.

Nothing is shared with the Mitsuba renderer but the scene description, the definitions of the quantities (the
presented radiance of shading.py) and the stratified sampler (strata.py): Embree intersects a triangulation of
the scene (two triangles per plane, twelve per box), the primary rays are cast again through pixel centres, the
directions are drawn with another seed and another number of strata, and the sun's shadow rays are Embree
occlusion queries. Spheres would need a tessellation whose error is not noise, so scenes with spheres are
refused.

Agreement means, for AO and for the indirect light's luminance, over the pixels checked:
- the mean difference is within 4 standard errors of 0 (plus 2e-4 for the references' rounding), and
- at most 1 % of pixels differ by more than 4 combined standard errors (sqrt(sigma_mitsuba^2 + sigma_embree^2)).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import LUMA
from . import strata, synth
from .format import load_capture
from .scene import SCENE_DIR, Box, Plane, Sphere, load_scene
from .shading import presented

PLANE_SIZE = 1000.0  # the same stand-in for an infinite plane as the Mitsuba renderer's


def _embree():
    try:
        import embreex.rtcore_scene as rtcs
        from embreex.mesh_construction import TriangleMesh
    except ImportError:
        raise CaptureError("the cross-check needs embreex (pip install 'embreex==4.4.0.post1')") from None
    return rtcs, TriangleMesh


def triangles(obj) -> np.ndarray:
    """The triangles (T, 3, 3) of a plane (a 2000-unit square) or a box."""
    if isinstance(obj, Plane):
        n = np.asarray(obj.normal, float)
        helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
        s = np.cross(helper, n)
        s /= np.linalg.norm(s)
        t = np.cross(n, s)
        c = n * obj.offset
        q = [c + (a * s + b * t) * PLANE_SIZE for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
        return np.array([[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
    if isinstance(obj, Box):
        lo, hi = np.asarray(obj.lo, float), np.asarray(obj.hi, float)

        def corner(i):  # bit k of i picks hi or lo on axis k
            return np.where([(i >> k) & 1 for k in range(3)], hi, lo)
        quads = [(0, 2, 6, 4), (1, 3, 7, 5), (0, 1, 5, 4), (2, 3, 7, 6), (0, 1, 3, 2), (4, 5, 7, 6)]
        return np.array([tri for a, b, c, d in quads
                         for tri in ([corner(a), corner(b), corner(c)], [corner(a), corner(c), corner(d)])])
    raise CaptureError("the cross-check triangulates planes and boxes exactly; a sphere's tessellation error "
                       "would not be noise, so scenes with spheres are not supported")


class EmbreeTracer:
    def __init__(self, objects):
        rtcs, TriangleMesh = _embree()
        self.scene = rtcs.EmbreeScene()
        self.objects = objects
        for obj in objects:  # one mesh per object: Embree's geomID is the object's index
            TriangleMesh(self.scene, triangles(obj).astype(np.float32))
        self.albedo = np.array([o.albedo for o in objects] + [(0, 0, 0)], float)
        self.emission = np.array([o.emission for o in objects] + [(0, 0, 0)], float)

    def hit(self, o, d):
        """(t, geometric normal, object index or -1) of the nearest hits of rays o + t d, d unit."""
        r = self.scene.run(np.ascontiguousarray(o, np.float32), np.ascontiguousarray(d, np.float32), output=1)
        geom = r["geomID"].astype(int)
        t = np.where(geom >= 0, r["tfar"].astype(float), np.inf)
        n = r["Ng"].astype(float)
        n /= np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-30)
        return t, n, geom

    def visible(self, o, d, maxt=None):
        dists = None if maxt is None else np.ascontiguousarray(np.broadcast_to(maxt, (len(o),)), np.float32)
        r = self.scene.run(np.ascontiguousarray(o, np.float32), np.ascontiguousarray(d, np.float32),
                           dists=dists, query="OCCLUDED")
        return np.asarray(r) < 0


@dataclass
class Agreement:
    quantity: str
    pixels: int
    mean_difference: float
    mean_se: float  # standard error of the mean difference
    outliers: float  # fraction of pixels beyond 4 combined standard errors
    rms_z: float  # root mean square of the per-pixel z-scores: about 1 or less when both sigmas are right

    @property
    def agrees(self) -> bool:
        return abs(self.mean_difference) <= 4 * self.mean_se + 2e-4 and self.outliers <= 0.01

    def __str__(self):
        return (f"{self.quantity}: {self.pixels} pixels, mean difference {self.mean_difference:+.5f} "
                f"(standard error {self.mean_se:.5f}), {100 * self.outliers:.2f} % beyond 4 sigma, "
                f"RMS z {self.rms_z:.2f}: {'agrees' if self.agrees else 'DISAGREES'}")


def estimate(scene: dict, tracer: EmbreeTracer, width: int, height: int, stride: int, spp: int, seed: int):
    """Embree's AO and indirect (with standard errors) at every `stride`-th pixel: (rows, cols, values)."""
    strata.grid_side(spp)
    cam = scene["camera"]
    d = synth.rays(width, height, cam["fov_y_degrees"])[::stride, ::stride]
    rows, cols = np.mgrid[0:height:stride, 0:width:stride]
    d = d.reshape(-1, 3)
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    t, n, geom = tracer.hit(np.zeros_like(d), d)
    surf = geom >= 0
    rows, cols, d, t, n, geom = rows.ravel()[surf], cols.ravel()[surf], d[surf], t[surf], n[surf], geom[surf]
    n = np.where(((n * d).sum(-1) > 0)[:, None], -n, n)
    P = d * t[:, None] + n * 1e-4
    R = scene["ao_radius"]
    dirs = strata.CosineStrata(n, spp, np.random.default_rng(seed))
    ao, gi = strata.StratifiedMean(dirs), strata.StratifiedMean(dirs)
    for k in range(spp):
        w = dirs.direction(k)
        th, nh, gh = tracer.hit(P, w)
        lum = np.zeros(len(P))
        hm = gh >= 0
        if hm.any():
            q = P[hm] + w[hm] * th[hm, None]
            nq = np.where(((nh[hm] * w[hm]).sum(-1) > 0)[:, None], -nh[hm], nh[hm])
            lum[hm] = presented(scene, tracer.visible, q, nq, tracer.albedo[gh[hm]], tracer.emission[gh[hm]]) @ LUMA
        ao.add(k, (th >= R).astype(float))
        gi.add(k, lum)
    return rows, cols, {"ao": (ao.mean, ao.sigma), "indirect": (gi.mean, gi.sigma)}


def crosscheck(capture_path: str | Path, scene_path: str | Path | None = None, stride: int = 4,
               spp: int = 256, seed: int = 11) -> list[Agreement]:
    if not 1 <= stride <= 64:
        raise CaptureError(f"--stride must be 1 to 64, got {stride}")
    cap = load_capture(capture_path)
    scene_path = Path(scene_path) if scene_path else SCENE_DIR / f"{Path(capture_path).name}.json"
    scene = load_scene(scene_path)
    if any(isinstance(o, Sphere) for o in scene["objects"]):
        raise CaptureError(f"{scene_path}: has spheres; the cross-check supports planes and boxes only")
    if scene.get("game_ao_radius") is not None:
        raise CaptureError(f"{scene_path}: darkens its ambient term with the game's own AO, which the cross-check "
                           "does not model")
    for k in ("ao", "ao_sigma", "indirect", "indirect_sigma"):
        if k not in cap.references:
            raise CaptureError(f"{capture_path}: has no '{k}' reference to cross-check")
    if abs(cap.reference_info["ao"]["radius"] - scene["ao_radius"]) > 1e-6:
        raise CaptureError(f"{capture_path}: its AO radius differs from {scene_path}'s: not rendered from it")
    rows, cols, est = estimate(scene, EmbreeTracer(scene["objects"]), cap.width, cap.height, stride, spp, seed)
    refs = cap.references  # stored as the screen shows them, whatever the depth convention
    out = []
    for name in ("ao", "indirect"):
        mine, my_sigma = est[name]
        ref = refs[name][rows, cols].astype(float)
        sigma = refs[f"{name}_sigma"][rows, cols].astype(float)
        if name == "indirect":
            ref, sigma = ref @ LUMA, np.sqrt((sigma ** 2) @ LUMA ** 2)
        ok = ref >= 0  # both tracers found a surface
        if ok.mean() < 0.99:
            raise CaptureError(f"{capture_path}: {100 * (1 - ok.mean()):.1f} % of the pixels Embree hits have no "
                               f"reference: the capture was not rendered from {scene_path}")
        diff = (ref - mine)[ok]
        both = np.sqrt(sigma[ok] ** 2 + my_sigma[ok] ** 2 + 1e-8)  # 1e-4: half-float rounding
        out.append(Agreement(name, int(ok.sum()), float(diff.mean()), float(np.sqrt((both ** 2).sum()) / ok.sum()),
                             float((np.abs(diff) > 4 * both).mean()), float(np.sqrt(((diff / both) ** 2).mean()))))
    return out
