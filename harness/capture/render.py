"""`ssilvb capture render SCENE`: a capture with path-traced references, rendered with Mitsuba 3 on the CPU.

Mitsuba (variant llvm_ad_rgb, which needs Debian's libllvm19) is the ray tracer: it builds the scene and
intersects every ray. The rays are cast here, so that G-buffer values come from rays through pixel centres,
as a rasterizer samples them (Mitsuba's `aov` integrator box-filters pixels and its depth is not view z).

Light model, the one games use before any screen-space pass: a sun (directional light with shadows) and an
unoccluded ambient term (albedo x ambient radiance), plus emission. What the capture stores:
- colour: what the game presents: direct sun light + unoccluded ambient + emission (sRGB-encoded or linear);
- depth: hardware depth of view z through pixel centres, in the scene's convention;
- references, per pixel (-1 where there is no surface):
  ao           cosine-weighted visibility within the scene's AO radius;
  indirect     one bounce of diffuse light, as normalised irradiance E / pi (the quantity SSILVB's indirect
               output estimates): the mean, over cosine-distributed directions, of the radiance the game
               presents at the first surface hit (the light the shader can see, now with true visibility
               and including what is off screen or hidden);
  indirect_near  the same, from surfaces within the AO radius only: what a screen-space method with that
               radius can gather at best, separating its own error from the radius's;
  ambient      the ambient term with its true (unbounded) visibility: albedo x ambient x sky visibility;
  final        the ground-truth frame in linear light: direct + occluded ambient + albedo x indirect + emission;
  normals, albedo   the G-buffer;
  ao_sigma, indirect_sigma   the standard error of each pixel's estimate, for statistical tolerances.
Directions are stratified (Malley's method over a jittered grid), `spp` of them per pixel.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from . import synth
from .format import write_capture
from .scene import Box, Plane, load_scene

MITSUBA = ("mitsuba==3.9.1", "drjit==1.5.0")


# -------------------------------------------------------------------------------------------------------------
# Mitsuba

def ensure_mitsuba():
    """Import Mitsuba in its LLVM variant, installing it (and Debian's libllvm19) the first time."""
    if not any(Path(p).exists() for p in ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so.1", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")):
        if shutil.which("apt-get") is None:
            raise CaptureError("Mitsuba's LLVM variant needs libLLVM 19 (Debian: libllvm19)")
        print("capture render: installing Debian's libllvm19 (Mitsuba's LLVM back end)", file=sys.stderr)
        sudo = [] if os.geteuid() == 0 else ["sudo"]
        subprocess.run(sudo + ["apt-get", "install", "-y", "-qq", "libllvm19"], check=True,
                       stdout=subprocess.DEVNULL)
    try:
        import mitsuba as mi
    except ImportError:
        print(f"capture render: installing {' '.join(MITSUBA)} into this environment", file=sys.stderr)
        subprocess.run([sys.executable, "-m", "pip", "install", "-q", *MITSUBA], check=True)
        import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    return mi


def _mitsuba_scene(mi, objects):
    shapes = {"type": "scene"}
    for k, obj in enumerate(objects):
        emission = obj.emission
        if isinstance(obj, Plane):
            n = np.asarray(obj.normal)
            helper = np.array([1.0, 0, 0]) if abs(n[0]) < 0.9 else np.array([0, 1.0, 0])
            s = np.cross(helper, n)
            s /= np.linalg.norm(s)
            t = np.cross(n, s)
            size = 1000.0  # a finite rectangle standing in for the plane: far beyond any far plane used
            m = np.eye(4)
            m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = s * size, t * size, n, n * obj.offset
            shape = {"type": "rectangle", "to_world": mi.ScalarTransform4f(m.tolist())}
        elif isinstance(obj, Box):
            lo, hi = np.asarray(obj.lo), np.asarray(obj.hi)
            shape = {"type": "cube", "to_world": mi.ScalarTransform4f().translate(((lo + hi) / 2).tolist())
                     @ mi.ScalarTransform4f().scale(((hi - lo) / 2).tolist())}
        else:
            shape = {"type": "sphere", "center": list(obj.centre), "radius": obj.radius}
        shape["bsdf"] = {"type": "diffuse", "reflectance": {"type": "rgb", "value": list(obj.albedo)}}
        if any(emission):
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": list(emission)}}
        shapes[f"s{k}"] = shape
    return mi.load_dict(shapes)


class _Tracer:
    """Nearest hits (with the surface's albedo and emission, from its Mitsuba BSDF and area emitter) and
    visibility, from numpy arrays."""

    def __init__(self, mi, objects):
        self.mi = mi
        self.scene = _mitsuba_scene(mi, objects)

    def _ray(self, o, d, maxt):
        mi = self.mi
        return mi.Ray3f(mi.Point3f(*[mi.Float(np.ascontiguousarray(o[:, i], np.float32)) for i in range(3)]),
                        mi.Vector3f(*[mi.Float(np.ascontiguousarray(d[:, i], np.float32)) for i in range(3)]),
                        mi.Float(np.ascontiguousarray(np.broadcast_to(np.minimum(maxt, 1e30), (len(o),)), np.float32)))

    def hit(self, o, d):
        """(t, normal, albedo, emission) of the nearest surface; t = inf on a miss."""
        si = self.scene.ray_intersect(self._ray(o, d, np.inf))
        valid = np.array(si.is_valid())
        t = np.where(valid, np.array(si.t), np.inf)
        n = np.stack([np.array(si.n.x), np.array(si.n.y), np.array(si.n.z)], -1)
        alb = si.bsdf().eval_diffuse_reflectance(si, valid)
        emi = si.emitter(self.scene).eval(si, valid)
        as_np = lambda c: np.stack([np.array(c.x), np.array(c.y), np.array(c.z)], -1)  # noqa: E731
        mask = valid[:, None]
        return t, n, np.where(mask, as_np(alb), 0), np.where(mask, as_np(emi), 0)

    def visible(self, o, d, maxt=np.inf):
        return ~np.array(self.scene.ray_test(self._ray(o, d, maxt)))


def _cosine_dirs(n, k, spp, rng):
    """Direction k of `spp` stratified cosine-weighted directions around each normal (M, 3)."""
    g = int(math.isqrt(spp))
    i, j = k // g, k % g
    u1 = (i + rng.random(len(n))) / g
    u2 = (j + rng.random(len(n))) / g
    r, phi = np.sqrt(u1), 2 * np.pi * u2
    t1, t2 = synth.tangent_frame(n)
    return (r * np.cos(phi))[:, None] * t1 + (r * np.sin(phi))[:, None] * t2 + np.sqrt(1 - u1)[:, None] * n


def render(scene_path: str | Path, width: int, height: int, spp: int = 256, out: str | Path | None = None,
           overwrite: bool = False, seed: int = 7, progress=print) -> Path:
    scene = load_scene(scene_path)
    if int(math.isqrt(spp)) ** 2 != spp:
        raise CaptureError(f"--spp must be a square number (stratified directions), got {spp}")
    mi = ensure_mitsuba()
    objects = scene["objects"]
    tr = _Tracer(mi, objects)
    rng = np.random.default_rng(seed)
    cam = scene["camera"]
    L = np.asarray(scene["sun_direction"])
    E = np.asarray(scene["sun_irradiance"])
    A = np.asarray(scene["ambient"])

    d = synth.rays(width, height, cam["fov_y_degrees"]).reshape(-1, 3)
    dn = d / np.linalg.norm(d, axis=-1, keepdims=True)
    t, n, alb, emi = tr.hit(np.zeros_like(dn), dn)
    surf = np.isfinite(t)
    P = dn * np.where(surf, t, 0)[:, None]
    n = np.where((np.einsum("ij,ij->i", n, dn) > 0)[:, None], -n, n)  # facing the camera
    z = np.where(surf, P[:, 2], np.inf)

    def presented(points, normals, a, e):
        """The radiance a game presents at surface points: albedo (sun / pi + ambient) + emission."""
        ndl = np.clip(normals @ L, 0, None)
        lit = ndl > 0
        vis = np.zeros(len(points), bool)
        if lit.any():
            vis[lit] = tr.visible(points[lit] + normals[lit] * 1e-4, np.broadcast_to(L, (lit.sum(), 3)).copy())
        return a * (E * (ndl * vis)[:, None] / np.pi + A) + e

    direct = np.zeros((len(P), 3))
    direct[surf] = presented(P[surf], n[surf], alb[surf], 0) - alb[surf] * A
    colour_lin = np.where(surf[:, None], direct + alb * A + emi, A)  # the sky shows the ambient radiance

    # Hemisphere estimates at every surface pixel: AO within the radius, sky visibility, one bounce.
    S = np.flatnonzero(surf)
    Ps, Ns = P[S] + n[S] * 1e-4, n[S]
    R = scene["ao_radius"]
    ao_sum = np.zeros(len(S)); ao_sq = np.zeros(len(S))
    sky_sum = np.zeros(len(S))
    gi_sum = np.zeros((len(S), 3)); gi_sq = np.zeros((len(S), 3))
    near_sum = np.zeros((len(S), 3))
    for k in range(spp):
        w = _cosine_dirs(Ns, k, spp, rng)
        th, nh, ah, eh = tr.hit(Ps, w)
        ao = (th >= R).astype(float)
        ao_sum += ao
        ao_sq += ao * ao
        sky_sum += ~np.isfinite(th)
        rad = np.zeros((len(S), 3))
        hitm = np.isfinite(th)
        if hitm.any():
            q = Ps[hitm] + w[hitm] * th[hitm, None]
            nq = np.where((np.einsum("ij,ij->i", nh[hitm], w[hitm]) > 0)[:, None], -nh[hitm], nh[hitm])
            rad[hitm] = presented(q, nq, ah[hitm], eh[hitm])
        gi_sum += rad
        gi_sq += rad * rad
        near_sum += np.where((th < R)[:, None], rad, 0)
        if progress and (k + 1) % max(1, spp // 4) == 0:
            progress(f"capture render {scene['name']}: {k + 1}/{spp} directions")

    def per_pixel(vals, channels):
        img = np.full((width * height, channels), -1.0, np.float32)
        img[S] = vals.reshape(len(S), channels)
        return img.reshape(height, width, channels)

    ao_mean = ao_sum / spp
    ao_sigma = np.sqrt(np.maximum(ao_sq / spp - ao_mean ** 2, 0) / spp)
    gi_mean = gi_sum / spp
    gi_sigma = np.sqrt(np.maximum(gi_sq / spp - gi_mean ** 2, 0) / spp)
    ambient_occ = alb[S] * A * (sky_sum / spp)[:, None]
    final = colour_lin.copy()
    final[S] = direct[S] + ambient_occ + alb[S] * gi_mean + emi[S]

    raw, settings = synth.encode_depth(z.reshape(height, width), cam["near"], cam["far"], scene["depth"])
    enc = scene["colour_encoding"]
    colour = colour_lin.reshape(height, width, 3)
    if enc == "srgb":
        c = np.clip(colour, 0, 1)
        colour = np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)
    refs = {
        "ao": (per_pixel(ao_mean, 1)[..., 0], {"radius": R, "rays": spp}),
        "ao_sigma": (per_pixel(ao_sigma, 1)[..., 0], {"rays": spp}),
        "indirect": (per_pixel(gi_mean, 3), {"rays": spp, "quantity": "normalised irradiance E/pi"}),
        "indirect_sigma": (per_pixel(gi_sigma, 3), {"rays": spp}),
        "indirect_near": (per_pixel(near_sum / spp, 3), {"rays": spp, "radius": R,
                                                          "quantity": "indirect from surfaces within radius"}),
        "ambient": (per_pixel(ambient_occ, 3), {"rays": spp}),
        "final": (final.reshape(height, width, 3).astype(np.float32), {"rays": spp, "encoding": "linear"}),
        "normals": (per_pixel(n[S], 3), {}),
        "albedo": (per_pixel(alb[S], 3), {}),
    }
    folder = Path(out) if out else Path(scene_path).resolve().parent.parent / f"{scene['name']}"
    write_capture(folder, colour.astype(np.float32), raw, cam, settings, enc,
                  f"{scene['description']} (Mitsuba 3 references, {spp} directions per pixel)", overwrite, refs)
    return folder
