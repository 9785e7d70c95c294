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
Directions are stratified (Malley's method over a jittered grid), `spp` of them per pixel; the light of
emissive boxes and spheres is also sampled on the emitters and combined by multiple importance sampling
(_Lights). Standard errors come from collapsed pairs of strata, and the noisy references keep 8 bits of
mantissa (format.round_mantissa), which a 5 % noise does not notice and the compressor does.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import to_srgb
from . import strata, synth
from .format import round_mantissa, write_capture
from .scene import Box, Plane, Sphere, load_scene
from .shading import presented

MITSUBA = ("mitsuba==3.9.1", "drjit==1.5.0")
LIBLLVM = ("/usr/lib/x86_64-linux-gnu/libLLVM-19.so.1", "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1")


# -------------------------------------------------------------------------------------------------------------
# Mitsuba

def ensure_mitsuba():
    """Import Mitsuba in its LLVM variant, installing it (and Debian's libllvm19) the first time."""
    if not any(Path(p).exists() for p in LIBLLVM):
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


def _numpy3(c) -> np.ndarray:
    """A Mitsuba 3-vector array as (M, 3) numpy."""
    return np.stack([np.array(c.x), np.array(c.y), np.array(c.z)], -1)


class _Tracer:
    """Nearest hits (with the surface's albedo and emission, from its Mitsuba BSDF and area emitter) and
    visibility, from numpy arrays."""

    def __init__(self, mi, objects):
        self.mi = mi
        self.scene = _mitsuba_scene(mi, objects)

    def _ray(self, o, d, maxt):
        mi = self.mi

        def col(a, i):
            return mi.Float(np.ascontiguousarray(a[:, i], np.float32))
        ray = mi.Ray3f(mi.Point3f(*[col(o, i) for i in range(3)]), mi.Vector3f(*[col(d, i) for i in range(3)]))
        # (Ray3f's third positional argument is the time, not maxt: set maxt by name.)
        ray.maxt = mi.Float(np.ascontiguousarray(np.broadcast_to(np.minimum(maxt, 3e38), (len(o),)), np.float32))
        return ray

    def hit(self, o, d):
        """(t, normal, albedo, emission) of the nearest surface; t = inf on a miss."""
        import drjit as dr
        si = self.scene.ray_intersect(self._ray(o, d, np.inf))
        valid = si.is_valid()
        alb = si.bsdf().eval_diffuse_reflectance(si, valid)
        emi = si.emitter(self.scene).eval(si, valid)
        # One kernel for everything: converting the lazy arrays one by one re-traced the rays for each.
        dr.eval(valid, si.t, si.n, alb, emi)
        valid = np.array(valid)
        t = np.where(valid, np.array(si.t), np.inf)
        mask = valid[:, None]
        return t, _numpy3(si.n), np.where(mask, _numpy3(alb), 0), np.where(mask, _numpy3(emi), 0)

    def visible(self, o, d, maxt=np.inf):
        return ~np.array(self.scene.ray_test(self._ray(o, d, maxt)))


class _Lights:
    """Light sampling for emissive boxes and spheres, combined with the cosine-distributed rays by multiple
    importance sampling (Veach and Guibas 1995, balance heuristic). Cosine rays alone rarely hit a small emitter
    (`--no-light-sampling`: emissive-patch's indirect light has 74 % relative noise at 400 directions, 9 %
    with them); light samples alone blow
    up where a surface touches an emitter (1/r^2). With the balance heuristic both estimators of an emitter's
    contribution become Le p_cos / (p_cos + p_light): bounded by its radiance.

    Light samples: points on the faces of a box that the shading point is in front of, a face chosen in
    proportion to its area; directions uniform in the cone a sphere subtends (pbrt 4th ed., section 6.2.4).
    Emissive planes are infinite: their emission stays with the cosine rays (p_light = 0)."""

    def __init__(self, objects, P):
        """For the emitters among `objects`, seen from the shading points P (M, 3): what depends only on the
        points (which faces they are in front of, the cones spheres subtend) is computed once here, not for
        every direction."""
        self.P = P
        self.boxes, self.spheres = [], []
        for o in objects:
            if not any(o.emission):
                continue
            e = np.asarray(o.emission, float)
            if isinstance(o, Box):
                lo, hi = np.asarray(o.lo, float), np.asarray(o.hi, float)
                origin, ea, eb, normal = [], [], [], []
                for axis in range(3):
                    a, b = (axis + 1) % 3, (axis + 2) % 3
                    for side, corner in ((-1.0, lo), (1.0, hi)):
                        o_ = lo.copy()
                        o_[axis] = corner[axis]
                        u, v, n = np.zeros(3), np.zeros(3), np.zeros(3)
                        u[a], v[b], n[axis] = hi[a] - lo[a], hi[b] - lo[b], side
                        origin.append(o_), ea.append(u), eb.append(v), normal.append(n)
                origin, ea, eb, normal = (np.array(x) for x in (origin, ea, eb, normal))
                area = np.linalg.norm(ea, axis=-1) * np.linalg.norm(eb, axis=-1)
                # Only faces a point is in front of can send it light: their areas (M, 6), 0 for the others.
                facing = np.where(np.einsum("mk,fk->mf", P, normal) - (origin * normal).sum(-1) > 1e-3, area, 0.0)
                self.boxes.append({"lo": lo, "hi": hi, "origin": origin, "ea": ea, "eb": eb, "normal": normal,
                                   "facing": facing, "W": facing.sum(-1), "cum": np.cumsum(facing, -1), "e": e})
            elif isinstance(o, Sphere):
                c, R = np.asarray(o.centre, float), float(o.radius)
                to_c = c - P
                d = np.linalg.norm(to_c, axis=-1)
                axis = to_c / np.maximum(d, 1e-30)[:, None]
                t1, t2 = strata.tangent_frame(axis)
                self.spheres.append({"c": c, "R": R, "d": d, "outside": d > R * (1 + 1e-6), "axis": axis,
                                     "t1": t1, "t2": t2, "e": e,
                                     "cos_max": np.sqrt(np.maximum(0, 1 - (R / np.maximum(d, R)) ** 2))})

    def __bool__(self):
        return bool(self.boxes or self.spheres)

    def pdf(self, idx, q):
        """The light sampler's solid-angle density, seen from the points P[idx], of the emitter points q (M, 3)
        that cosine rays hit; 0 where q is on no sampled emitter."""
        P = self.P[idx]
        out = np.zeros(len(P))
        v = q - P
        r2 = (v * v).sum(-1)
        w = v / np.sqrt(np.maximum(r2, 1e-30))[:, None]
        for b in self.boxes:
            eps = 1e-4 * max(1.0, float(np.abs(b["hi"] - b["lo"]).max()))
            on = np.all((q >= b["lo"] - eps) & (q <= b["hi"] + eps), -1)
            if not on.any():
                continue
            # The face q lies on: the one whose plane it is nearest to.
            face = np.abs(q @ b["normal"].T - (b["origin"] * b["normal"]).sum(-1)).argmin(-1)
            cos_y = -(b["normal"][face] * w).sum(-1)
            ok = on & (np.take_along_axis(b["facing"][idx], face[:, None], -1)[:, 0] > 0) & (cos_y > 0)
            out = np.where(ok, r2 / np.maximum(cos_y * b["W"][idx], 1e-30), out)
        for sp in self.spheres:
            on = np.abs(np.linalg.norm(q - sp["c"], axis=-1) - sp["R"]) < 1e-4 * max(1.0, sp["R"])
            ok = on & sp["outside"][idx]
            out = np.where(ok, 1 / np.maximum(2 * np.pi * (1 - sp["cos_max"][idx]), 1e-30), out)
        return out

    def sample(self, tr, N, u1, u2, radius):
        """(emission estimate, its part from within `radius`) at the points P with normals N, one sample of
        every emitter per call, stratified by the caller's (u1, u2)."""
        P = self.P
        total = np.zeros((len(P), 3))
        near = np.zeros((len(P), 3))
        for b in self.boxes:
            W, cum = b["W"], b["cum"]
            pick = np.minimum((u1[:, None] * W[:, None] >= cum).sum(-1), 5)
            lo_cum = np.where(pick > 0, np.take_along_axis(cum, np.maximum(pick - 1, 0)[:, None], -1)[:, 0], 0)
            wf = np.take_along_axis(b["facing"], pick[:, None], -1)[:, 0]
            s = np.clip((u1 * W - lo_cum) / np.maximum(wf, 1e-30), 0, 1)  # u1 re-used within the face
            y = b["origin"][pick] + s[:, None] * b["ea"][pick] + u2[:, None] * b["eb"][pick]
            self._add(tr, P, N, y, b["normal"][pick], W, b["e"], radius, total, near, W > 0)
        for sp in self.spheres:
            cos_max, d = sp["cos_max"], sp["d"]
            cos_t = 1 - u1 * (1 - cos_max)
            sin_t = np.sqrt(np.maximum(0, 1 - cos_t ** 2))
            phi = 2 * np.pi * u2
            w = ((sin_t * np.cos(phi))[:, None] * sp["t1"] + (sin_t * np.sin(phi))[:, None] * sp["t2"]
                 + cos_t[:, None] * sp["axis"])
            t = d * cos_t - np.sqrt(np.maximum(0, sp["R"] ** 2 - (d * sin_t) ** 2))
            y = P + w * t[:, None]
            ny = (y - sp["c"]) / sp["R"]
            # Solid-angle pdf 1 / (2 pi (1 - cos_max)) turned into an area weight: dA = r^2 / cos' dw.
            weight = 2 * np.pi * (1 - cos_max) * t ** 2 / np.maximum(-(ny * w).sum(-1), 1e-12)
            self._add(tr, P, N, y, ny, weight, sp["e"], radius, total, near, sp["outside"])
        return total, near

    @staticmethod
    def _add(tr, P, N, y, ny, inv_pdf_area, e, radius, total, near, ok):
        v = y - P
        r = np.linalg.norm(v, axis=-1)
        w = v / np.maximum(r, 1e-30)[:, None]
        cos_p = (N * w).sum(-1)
        cos_y = -(ny * w).sum(-1)
        ok = ok & (cos_p > 0) & (cos_y > 0) & (r > 1e-6)
        if not ok.any():
            return
        idx = np.flatnonzero(ok)
        vis = tr.visible(P[idx], w[idx], r[idx] * (1 - 1e-4))
        idx = idx[vis]
        # Balance heuristic: Le cos/pi / (p_light + p_cos), with p_light = r^2 / (cos' x area weight).
        p_cos = cos_p[idx] / np.pi
        p_light = r[idx] ** 2 / (cos_y[idx] * inv_pdf_area[idx])
        g = p_cos / (p_cos + p_light)
        total[idx] += g[:, None] * e
        inr = r[idx] < radius
        near[idx[inr]] += g[inr, None] * e


def _game_ao(scene: dict, tr: _Tracer, points: np.ndarray, normals: np.ndarray, rng) -> np.ndarray | None:
    """The game's own AO at surface points, as their presented radiance carries it: one cosine-distributed ray
    per point within the game's AO radius, 0 or 1. Its mean over the many directions that reach a point's
    neighbourhood is the AO itself, so the bounce stays unbiased (with a little more noise)."""
    r = scene.get("game_ao_radius")
    if r is None:
        return None
    t1, t2 = strata.tangent_frame(normals)
    u1, u2 = rng.random(len(points)), rng.random(len(points))
    s, phi = np.sqrt(u1), 2 * np.pi * u2
    w = (s * np.cos(phi))[:, None] * t1 + (s * np.sin(phi))[:, None] * t2 + np.sqrt(1 - u1)[:, None] * normals
    return tr.visible(points + normals * 1e-4, w, np.full(len(points), r)).astype(float)


def _hemisphere(scene: dict, tr: _Tracer, Ps: np.ndarray, Ns: np.ndarray, dirs: strata.CosineStrata,
                lights: _Lights, progress, rng=None):
    """The hemisphere estimates at the shading points Ps (normals Ns) over the directions `dirs`: AO within the
    scene's AO radius and one bounce of presented radiance (strata.StratifiedMean each), and the sums over the
    directions of sky visibility, of the bounce from surfaces within the radius and of the visibility within
    the game's own AO radius (where the scene has one)."""
    spp, R = dirs.spp, scene["ao_radius"]
    R_game = scene.get("game_ao_radius")
    ao, gi = strata.StratifiedMean(dirs), strata.StratifiedMean(dirs)
    sky_sum = np.zeros(len(Ps))
    game_sum = np.zeros(len(Ps))
    near_sum = np.zeros((len(Ps), 3))
    started = time.monotonic()
    for k in range(spp):
        w = dirs.direction(k)
        th, nh, ah, eh = tr.hit(Ps, w)
        sky_sum += ~np.isfinite(th)
        rad = np.zeros((len(Ps), 3))
        hitm = np.isfinite(th)
        if hitm.any():
            q = Ps[hitm] + w[hitm] * th[hitm, None]
            nq = np.where((np.einsum("ij,ij->i", nh[hitm], w[hitm]) > 0)[:, None], -nh[hitm], nh[hitm])
            e_hit = eh[hitm]
            if lights:  # the cosine ray's share of a sampled emitter's light (balance heuristic)
                p_cos = np.einsum("ij,ij->i", Ns[hitm], w[hitm]) / np.pi
                e_hit = e_hit * (p_cos / (p_cos + lights.pdf(hitm, q)))[:, None]
            rad[hitm] = presented(scene, tr.visible, q, nq, ah[hitm], e_hit, _game_ao(scene, tr, q, nq, rng))
        rad_near = np.where((th < R)[:, None], rad, 0)
        if lights:
            # The light sample reuses this direction's stratum, with its own jitter.
            e_all, e_near = lights.sample(tr, Ns, *dirs.cell(k), R)
            rad += e_all
            rad_near += e_near
        ao.add(k, (th >= R).astype(float))
        if R_game is not None:
            game_sum += th >= R_game
        gi.add(k, rad)
        near_sum += rad_near
        if progress and (k + 1) % max(1, spp // 8) == 0:
            el = time.monotonic() - started
            progress(f"capture render {scene['name']}: {k + 1}/{spp} directions, {el:.0f} s, "
                     f"about {el * (spp - k - 1) / (k + 1):.0f} s left")
    return ao, gi, sky_sum, near_sum, (game_sum / spp if R_game is not None else None)


def render(scene_path: str | Path, width: int, height: int, spp: int = 256, out: str | Path | None = None,
           overwrite: bool = False, seed: int = 7, progress=print, light_sampling: bool = True) -> Path:
    """Render `scene_path` at width x height with `spp` directions per pixel into the capture folder `out`
    (default: captures/<scene name>). `light_sampling=False` finds emitters by cosine rays alone (a check
    of the light sampler: both are unbiased)."""
    scene = load_scene(scene_path)
    strata.grid_side(spp)  # refuse a bad --spp before installing or starting anything
    folder = Path(out) if out else Path(scene_path).resolve().parent.parent / f"{scene['name']}"
    if folder.exists() and not overwrite:  # before minutes of rendering, not after
        raise CaptureError(f"{folder}: already exists (pass --overwrite to replace it)")
    mi = ensure_mitsuba()
    objects = scene["objects"]
    tr = _Tracer(mi, objects)
    rng = np.random.default_rng(seed)
    cam = scene["camera"]
    A = np.asarray(scene["ambient"])

    d = synth.rays(width, height, cam["fov_y_degrees"]).reshape(-1, 3)
    dn = d / np.linalg.norm(d, axis=-1, keepdims=True)
    t, n, alb, emi = tr.hit(np.zeros_like(dn), dn)
    surf = np.isfinite(t)
    P = dn * np.where(surf, t, 0)[:, None]
    n = np.where((np.einsum("ij,ij->i", n, dn) > 0)[:, None], -n, n)  # facing the camera
    z = np.where(surf, P[:, 2], np.inf)

    # Hemisphere estimates at every surface pixel: AO within the radius, sky visibility, one bounce, from
    # stratified cosine-weighted directions with collapsed-strata standard errors (strata.py).
    S = np.flatnonzero(surf)
    Ps, Ns = P[S] + n[S] * 1e-4, n[S]
    R = scene["ao_radius"]
    dirs = strata.CosineStrata(Ns, spp, rng)
    lights = _Lights(objects if light_sampling else [], Ps)
    ao, gi, sky_sum, near_sum, game_ao = _hemisphere(scene, tr, Ps, Ns, dirs, lights, progress, rng)

    # What the game presents: direct light, the ambient term (darkened by the game's own AO where the scene
    # has one) and emission; the background shows the sky.
    direct = np.zeros((len(P), 3))
    direct[surf] = presented(scene, tr.visible, P[surf], n[surf], alb[surf], 0) - alb[surf] * A
    ambient_presented = alb * A
    if game_ao is not None:
        ambient_presented[S] *= game_ao[:, None]
    colour_lin = np.where(surf[:, None], direct + ambient_presented + emi, np.asarray(scene["sky"]))

    def per_pixel(vals, channels):
        img = np.full((width * height, channels), -1.0, np.float32)
        img[S] = vals.reshape(len(S), channels)
        return img.reshape(height, width, channels)

    ao_mean, ao_sigma, gi_mean, gi_sigma = ao.mean, ao.sigma, gi.mean, gi.sigma
    ambient_occ = alb[S] * A * (sky_sum / spp)[:, None]
    final = colour_lin.copy()
    final[S] = direct[S] + ambient_occ + alb[S] * gi_mean + emi[S]

    raw, settings = synth.encode_depth(z.reshape(height, width), cam["near"], cam["far"], scene["depth"])
    enc = scene["colour_encoding"]
    colour = colour_lin.reshape(height, width, 3)
    if enc == "srgb":
        colour = to_srgb(colour)
    # Values with noise of 1 % and more keep 8 bits of mantissa, noise estimates 6 (format.round_mantissa).
    V, E = {"mantissa_bits": 8}, {"mantissa_bits": 6}

    def q8(a):
        return round_mantissa(a, 8)
    refs = {
        "ao": (per_pixel(ao_mean, 1)[..., 0], {"radius": R, "rays": spp}),
        "ao_sigma": (round_mantissa(per_pixel(ao_sigma, 1)[..., 0], 6), {"rays": spp, **E}),
        "indirect": (q8(per_pixel(gi_mean, 3)), {"rays": spp, "quantity": "normalised irradiance E/pi", **V}),
        "indirect_sigma": (round_mantissa(per_pixel(gi_sigma, 3), 6), {"rays": spp, **E}),
        "indirect_near": (q8(per_pixel(near_sum / spp, 3)), {"rays": spp, "radius": R,
                                                              "quantity": "indirect from surfaces within radius", **V}),
        "ambient": (q8(per_pixel(ambient_occ, 3)), {"rays": spp, **V}),
        "presented_ambient": (q8(per_pixel(ambient_presented[S], 3)), {"rays": spp, **V}),
        "final": (q8(final.reshape(height, width, 3)), {"rays": spp, "encoding": "linear", **V}),
        "normals": (per_pixel(n[S], 3), {}),
        "albedo": (per_pixel(alb[S], 3), {}),
    }
    write_capture(folder, colour.astype(np.float32), raw, cam, settings, enc,
                  f"{scene['description']} (Mitsuba 3 references, {spp} directions per pixel)", overwrite, refs)
    return folder
