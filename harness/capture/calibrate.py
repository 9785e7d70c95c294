"""`ssilvb calibrate`: a game's depth settings and camera, inferred from its frames.

A user who drops the effect into a game must know settings the game never tells ReShade: the depth
convention (upside down, mirrored, reversed, logarithmic), ReShade's far-plane setting, the vertical field of
view and the near plane. Wrong ones cost more than the effect gains (issue 12: on demo-room a wrong depth flag
gives an AO error worse than switching the effect off). This module reads them off the frame, each from
geometric evidence, and says "unknown" where the evidence does not decide:

- Flips: depth discontinuities and creases are colour edges too, at the same pixel. Of the four ways to lay the
  depth buffer over the colour, the right one correlates best with the colour's edges. A flip the
  depth is symmetric under changes nothing the effect sees, and is reported as such.
- Reversed: standard depth crowds towards 1 (d = 1 - n/z for z >> n), reversed depth towards 0.
- Logarithmic: under the right decoding, inverse depth is an affine function of the screen position on every
  plane (n.P = c gives 1/z = (n_x tx x + n_y ty y + n_z) / c); ReShade's logarithmic curve bends it. The planes
  are found where the second differences of inverse depth vanish, and each hypothesis is scored by its
  residual from an affine fit over them.
- Far plane and field of view: neither bends a plane (the far plane adds a constant to inverse depth, a
  projective map of space; the FOV scales x and y), so planarity cannot tell them. Angles can: most scenes
  are built of planes that meet at right angles or are parallel (the Manhattan assumption, Coughlan and
  Yuille, ICCV 1999), and a sphere stays a sphere only under the right FOV. The search minimises both
  errors over (FOV, 1/far); each value's interval is where the error stays within its tolerance.
  A camera whose axes are aligned with every plane of the scene (the bundled synthetic scenes without a
  sphere) cannot give its FOV: scaling x and y maps that scene onto another valid one. Calibrate says so.
- Near plane: geometry has no scale. One known length gives it: the eye height above the floor plane
  (`eye_height`, needs the FOV) or the view depth at one pixel (`known_distance`).

Everything runs on the raw depth buffer as the effect's DEPTH texture reads it, with ReShade's linearisation
(ReShade.fxh, crosire/reshade-shaders): d = raw, undone logarithm (exp(d ln 1.01) - 1) / 0.01, d = 1 - d if
reversed, and z / near = F / (F - d (F - 1)) with F the far-plane setting, so near / z = 1 - d + d / F.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from ..errors import CaptureError
from ..io import LUMA

LN_101 = math.log1p(0.01)
FLAG_KEYS = {"upside_down": "RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN", "mirrored": "RESHADE_DEPTH_INPUT_IS_MIRRORED",
             "reversed": "RESHADE_DEPTH_INPUT_IS_REVERSED", "logarithmic": "RESHADE_DEPTH_INPUT_IS_LOGARITHMIC"}
FAR_KEY = "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE"
# What calibrate writes for a buffer with no measurable far plane (reversed infinite): view depth is then off
# by z / (near F), 1e-4 at 100 m with near 0.1 (captures/README.md).
INFINITE_FAR = 1e7

# Tolerances of the angle search: a plane pair counts as off-Manhattan beyond TRUNCATE_DEGREES (its error is
# capped, so a slanted roof does not pull the FOV); an interval holds the parameters whose summed error is
# within one unit (or a quarter, if more) of the best, a plane pair's unit being PLANE_SIGMA_DEGREES and a
# sphere's SPHERE_SIGMA of the region's size. Set on the bundled captures, whose planes and spheres are exact.
TRUNCATE_DEGREES = 5.0
PLANE_SIGMA_DEGREES = 0.1
SPHERE_SIGMA = 1e-3
FOV_RANGE = (10.0, 120.0)  # vertical; wider, every plane with r != 0 turns to face the camera (a false fit)
FOV_UNKNOWN_HALF_WIDTH = 5.0  # an interval wider than +-5 degrees is no measurement
MIN_PLANE_PIXELS = 40
MIN_PLANE_WIDTH = 2.0   # pixels: the standard deviation of a plane region across its narrow axis
MAX_PLANES = 40
MIN_SPHERE_PIXELS = 16
MAX_SPHERE_POINTS = 400


@dataclass
class Finding:
    """One inferred setting: its value (None: unknown), a confidence in [0, 1], an interval for continuous
    values, and the evidence in words. `immaterial`: on this frame every value decodes the same depth (up to
    scale), and the value given is ReShade's default."""
    value: float | int | None
    confidence: float
    evidence: str
    interval: tuple[float, float] | None = None
    immaterial: bool = False

    def json(self) -> dict:
        out = {"value": self.value, "confidence": round(float(self.confidence), 3), "evidence": self.evidence}
        if self.interval is not None:
            out["interval"] = [float(f"{v:.6g}") if math.isfinite(v) else None for v in self.interval]
        if self.immaterial:
            out["immaterial"] = True
        return out


@dataclass
class Frame:
    name: str
    depth: np.ndarray   # (H, W) raw depth as the DEPTH texture reads it
    colour: np.ndarray  # (H, W, 3)


@dataclass
class Calibration:
    """Per capture: capture.json key ("camera.fov_y_degrees", "reshade_depth.RESHADE_DEPTH_INPUT_IS_REVERSED")
    -> Finding."""
    frames: dict[str, dict[str, Finding]] = field(default_factory=dict)
    evidence: dict = field(default_factory=dict, repr=False)  # what `plot` draws: the frames' surfaces, the fit

    def json(self) -> dict:
        out: dict = {}
        for name, found in self.frames.items():
            entry: dict = {}
            for key, f in found.items():
                section, k = key.split(".", 1)
                entry.setdefault(section, {})[k] = f.json()
            out[name] = entry
        return out

    def known(self, name: str) -> dict[str, dict]:
        """The values calibrate is confident of, as capture.json sections."""
        out: dict = {}
        for key, f in self.frames[name].items():
            if f.value is not None:
                section, k = key.split(".", 1)
                out.setdefault(section, {})[k] = f.value
        return out


# -------------------------------------------------------------------------------------------------------------
# Decoding

def undo_logarithm(raw: np.ndarray) -> np.ndarray:
    return np.expm1(np.asarray(raw, np.float64) * LN_101) / 0.01


def inverse_depth(raw: np.ndarray, reversed_: bool, logarithmic: bool) -> np.ndarray:
    """near / z with an infinite far-plane setting (1 - d in ReShade's terms), in float64."""
    d = undo_logarithm(raw) if logarithmic else np.asarray(raw, np.float64)
    return d if reversed_ else 1.0 - d


def view_depth(raw: np.ndarray, settings: dict, near: float) -> np.ndarray:
    """View depth z of every pixel under ReShade depth settings (missing keys at ReShade's defaults), in the
    unit of `near`; inf where ReShade's linear depth reaches 0.999 (sky)."""
    raw = np.asarray(raw, np.float64) * settings.get("RESHADE_DEPTH_MULTIPLIER", 1)
    if settings.get(FLAG_KEYS["upside_down"], 0):
        raw = raw[::-1]
    if settings.get(FLAG_KEYS["mirrored"], 0):
        raw = raw[:, ::-1]
    d = undo_logarithm(raw) if settings.get(FLAG_KEYS["logarithmic"], 0) else raw
    if settings.get(FLAG_KEYS["reversed"], 1):
        d = 1.0 - d
    far = float(settings.get(FAR_KEY, 1000.0))
    lin = d / (d + far * (1.0 - d))
    z = near * (lin * (far - 1.0) + 1.0)
    return np.where(lin >= 0.999, np.inf, z)


def _orient(a: np.ndarray, upside_down: int, mirrored: int) -> np.ndarray:
    if upside_down:
        a = a[::-1]
    if mirrored:
        a = a[:, ::-1]
    return a


def _ndc(h: int, w: int) -> tuple[np.ndarray, np.ndarray]:
    """Screen coordinates of pixel centres in [-1, 1], x right, y up (row 0 is the top)."""
    x = np.broadcast_to((2.0 * (np.arange(w) + 0.5) / w - 1.0)[None, :], (h, w))
    y = np.broadcast_to((1.0 - 2.0 * (np.arange(h) + 0.5) / h)[:, None], (h, w))
    return x, y


# -------------------------------------------------------------------------------------------------------------
# Flips: depth features against colour edges

def _log_luminance(colour: np.ndarray) -> np.ndarray:
    lum = np.asarray(colour, np.float64)[..., :3] @ LUMA
    return np.log(np.maximum(lum, 0.0) + 1e-3)


def _depth_features(raw: np.ndarray) -> np.ndarray:
    """Pixels at a depth discontinuity (a jump of 5 % in z to a neighbour) or a crease (a second difference of
    inverse depth above 0.2 % of it). min(raw, 1 - raw) is near / z up to a constant in either convention."""
    q = np.minimum(raw, 1.0 - raw).astype(np.float64)
    lq = np.log(np.maximum(q, 1e-9))
    f = np.zeros(raw.shape, bool)
    jx = np.abs(np.diff(lq, axis=1)) > 0.05
    jy = np.abs(np.diff(lq, axis=0)) > 0.05
    f[:, 1:] |= jx
    f[:, :-1] |= jx
    f[1:] |= jy
    f[:-1] |= jy
    d2x, d2y = _second_differences(q)
    return f | (np.maximum(np.abs(d2x), np.abs(d2y)) > 2e-3 * q)


def _colour_edges(colour: np.ndarray) -> np.ndarray:
    """Pixels whose log luminance differs from a neighbour's by more than 0.02 (2 %)."""
    lum = _log_luminance(colour)
    c = np.zeros(lum.shape)
    dx, dy = np.abs(np.diff(lum, axis=1)), np.abs(np.diff(lum, axis=0))
    c[:, 1:] = np.maximum(c[:, 1:], dx)
    c[:, :-1] = np.maximum(c[:, :-1], dx)
    c[1:] = np.maximum(c[1:], dy)
    c[:-1] = np.maximum(c[:-1], dy)
    return c > 0.02


def _phi(a: np.ndarray, b: np.ndarray) -> float:
    """The correlation of two binary images (Pearson's phi): 1 where they coincide, 0 where independent."""
    a, b = a.ravel(), b.ravel()
    n11, n10, n01 = float((a & b).sum()), float((a & ~b).sum()), float((~a & b).sum())
    n00 = a.size - n11 - n10 - n01
    d = math.sqrt((n11 + n10) * (n01 + n00) * (n11 + n01) * (n10 + n00))
    return (n11 * n00 - n10 * n01) / d if d else 0.0


def _second_differences(w: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    d2x = np.zeros_like(w)
    d2y = np.zeros_like(w)
    d2x[:, 1:-1] = w[:, :-2] - 2.0 * w[:, 1:-1] + w[:, 2:]
    d2y[1:-1] = w[:-2] - 2.0 * w[1:-1] + w[2:]
    return d2x, d2y


def _flips(raw: np.ndarray, colour: np.ndarray) -> dict[str, Finding]:
    edges = _colour_edges(colour)
    q = np.minimum(raw, 1.0 - raw).astype(np.float64)
    score, symmetric = {}, {}
    for ud in (0, 1):
        for mi in (0, 1):
            r = _orient(raw, ud, mi)
            score[ud, mi] = _phi(_depth_features(r), edges)
            qf = np.minimum(r, 1.0 - r).astype(np.float64)
            symmetric[ud, mi] = float((np.abs(q - qf) <= 1e-4 * np.maximum(q, 1e-12)).mean()) >= 0.999
    # A flip the depth is symmetric under is no choice: take ReShade's default (no flip) for it.
    sym_ud, sym_mi = symmetric[1, 0] or symmetric[1, 1], symmetric[0, 1] or symmetric[1, 1]
    cands = {k: v for k, v in score.items() if not ((sym_ud and k[0]) or (sym_mi and k[1]))}
    best = max(cands, key=cands.get)
    others = sorted((v for k, v in cands.items() if k != best), reverse=True)
    margin = 1.0 - others[0] / cands[best] if others and cands[best] > 0 else (1.0 if cands[best] > 0 else 0.0)
    table = ", ".join(f"{'upside down' if k[0] else 'upright'}/{'mirrored' if k[1] else 'unmirrored'} "
                      f"{v:.2f}" for k, v in sorted(score.items()))
    out = {}
    for i, name in enumerate(("upside_down", "mirrored")):
        key = f"reshade_depth.{FLAG_KEYS[name]}"
        sym = (sym_ud, sym_mi)[i]
        if sym:
            out[key] = Finding(0, 1.0, "the depth is symmetric under this flip: either value decodes the same "
                                       "depth, so ReShade's default 0 is kept", immaterial=True)
        elif margin < 0.1 or cands[best] < 0.01:
            out[key] = Finding(None, margin, f"colour edges do not single out one orientation of the depth "
                                             f"(their correlation with depth edges and creases: {table})")
        else:
            out[key] = Finding(int(best[i]), min(1.0, margin / 0.3),
                               f"colour edges correlate with depth edges and creases at {cands[best]:.2f} in this "
                               f"orientation, at {others[0]:.2f} in the next ({table})")
    return out


# -------------------------------------------------------------------------------------------------------------
# Surfaces: planes (affine inverse depth) and sphere candidates

@dataclass
class _Surfaces:
    planes: np.ndarray                 # (K, 3): inverse depth = A x + B y + C over each plane
    plane_pixels: np.ndarray           # (K,)
    plane_masks: list
    spheres: list                      # [(x, y, w)] sample points of smooth curved regions
    valid: np.ndarray


def _plane_masks(raw: np.ndarray, w: np.ndarray) -> tuple[list, np.ndarray, np.ndarray]:
    """Connected regions where inverse depth has no second difference beyond its rounding (6 float32 steps of
    the raw value, and 1e-5 of its value for the decoding's own rounding): each is one plane."""
    valid = w > 1e-7
    ulp = np.spacing(np.abs(raw).astype(np.float32)).astype(np.float64)
    tol = 1e-5 * w + 6.0 * ulp
    d2x, d2y = _second_differences(w)
    flat = valid & (np.abs(d2x) <= tol) & (np.abs(d2y) <= tol)
    flat[0] = flat[-1] = False
    flat[:, 0] = flat[:, -1] = False
    n, labels = cv2.connectedComponents(flat.astype(np.uint8), connectivity=4)
    sizes = np.bincount(labels.ravel(), minlength=n)
    masks = []
    for k in np.argsort(-sizes):
        if k == 0 or sizes[k] < MIN_PLANE_PIXELS:
            continue
        m = labels == k
        # a region a pixel or two wide (a face seen edge-on) leaves the plane's slope across it unmeasured
        ys, xs = np.nonzero(m)
        if np.linalg.eigvalsh(np.cov(np.stack([xs, ys]).astype(float)))[0] < MIN_PLANE_WIDTH ** 2:
            continue
        masks.append(m)
        if len(masks) == MAX_PLANES:
            break
    return masks, flat, valid


def _surfaces(raw: np.ndarray, w: np.ndarray, planes=None) -> _Surfaces:
    """`planes`: _plane_masks(raw, w) when the caller has it already."""
    h, wd = w.shape
    x, y = _ndc(h, wd)
    masks, flat, valid = planes if planes is not None else _plane_masks(raw, w)
    coefs = np.array([_fit_plane(w, x, y, m)[0] for m in masks]).reshape(-1, 3)
    # Smooth curved regions: no jump of 2 % in z to any neighbour, not flat, eroded off their borders.
    lw = np.log(np.maximum(w, 1e-12))
    cont = valid.copy()
    jx = np.abs(np.diff(lw, axis=1)) > 0.02
    jy = np.abs(np.diff(lw, axis=0)) > 0.02
    cont[:, 1:] &= ~jx
    cont[:, :-1] &= ~jx
    cont[1:] &= ~jy
    cont[:-1] &= ~jy
    curved = cv2.erode((cont & ~flat).astype(np.uint8), np.ones((3, 3), np.uint8))
    n, labels = cv2.connectedComponents(curved, connectivity=4)
    spheres = []
    rng = np.random.default_rng(0)
    for k in range(1, n):
        ys, xs = np.nonzero(labels == k)
        if len(xs) < MIN_SPHERE_PIXELS or np.ptp(xs) < 4 or np.ptp(ys) < 4:
            continue
        if len(xs) > MAX_SPHERE_POINTS:
            pick = rng.choice(len(xs), MAX_SPHERE_POINTS, replace=False)
            ys, xs = ys[pick], xs[pick]
        spheres.append((x[ys, xs], y[ys, xs], w[ys, xs]))
    return _Surfaces(coefs, np.array([int(m.sum()) for m in masks]), masks, spheres, valid)


def _fit_plane(w, x, y, m) -> tuple[np.ndarray, float]:
    a = np.stack([x[m], y[m], np.ones(int(m.sum()))], 1)
    coef, *_ = np.linalg.lstsq(a, w[m], rcond=None)
    return coef, float(np.sqrt(np.mean((w[m] - a @ coef) ** 2)))


# -------------------------------------------------------------------------------------------------------------
# The angle search over (FOV, 1/far)

def _normals(planes: np.ndarray, ty: np.ndarray, g: np.ndarray, aspect: float) -> np.ndarray:
    """(M, K, 3) unit view-space normals of K planes under M (tan(fov_y / 2), 1 / far) pairs. With
    near / z = (1 - g) w + g and w = A x + B y + C on a plane, near / z = p x + q y + r and the normal is
    along (p / tx, q / ty, r)."""
    s = (1.0 - g)[:, None]
    n = np.stack([s * planes[None, :, 0] / (ty[:, None] * aspect), s * planes[None, :, 1] / ty[:, None],
                  s * planes[None, :, 2] + g[:, None]], -1)
    return n / np.linalg.norm(n, axis=-1, keepdims=True)


def _plane_error(surf_list, ty, g, aspect) -> np.ndarray:
    """Per frame, the weighted mean over its plane pairs of min(angle from parallel or perpendicular,
    TRUNCATE)^2 in degrees^2; summed over frames (independent evidence adds)."""
    total = np.zeros(len(ty))
    for s in surf_list:
        if len(s.planes) < 2:
            continue
        n = _normals(s.planes, ty, g, aspect)
        c = np.clip(np.abs(np.einsum("mki,mli->mkl", n, n)), 0.0, 1.0)
        theta = np.degrees(np.arccos(c))
        dev = np.minimum(np.minimum(theta, 90.0 - theta), TRUNCATE_DEGREES)
        wgt = np.minimum.outer(s.plane_pixels, s.plane_pixels).astype(float)
        np.fill_diagonal(wgt, 0.0)
        total += (dev ** 2 * wgt).sum((1, 2)) / wgt.sum()
    return total


def _sphere_error(surf_list, ty, g, aspect) -> np.ndarray:
    """Per frame, the mean over its sphere candidates of (RMS distance from the best-fitting sphere / the
    region's RMS extent)^2, each capped at 0.05^2 (a region no sphere fits says nothing); summed over frames."""
    total = np.zeros(len(ty))
    for s in surf_list:
        frame = np.zeros(len(ty))
        for x, y, w in s.spheres:
            z = 1.0 / ((1.0 - g)[:, None] * w[None] + g[:, None])                  # (M, N), near units
            p = np.stack([x[None] * (ty * aspect)[:, None] * z, y[None] * ty[:, None] * z, z], -1)
            # |P|^2 + D.P + E = 0, least squares in (D, E) (Pratt's algebraic fit), batched over M
            a = np.concatenate([p, np.ones(p.shape[:2] + (1,))], -1)
            b = -(p ** 2).sum(-1)
            ata = np.einsum("mni,mnj->mij", a, a) + 1e-12 * np.eye(4)
            sol = np.linalg.solve(ata, np.einsum("mni,mn->mi", a, b)[..., None])[..., 0]
            centre = -sol[:, :3] / 2.0
            r2 = (centre ** 2).sum(-1) - sol[:, 3]
            r = np.sqrt(np.maximum(r2, 1e-30))
            e = np.linalg.norm(p - centre[:, None], axis=-1) - r[:, None]
            # relative to the region's own size, not the radius: a stretched cap is fitted closely by a huge
            # sphere, which a division by the radius would reward
            extent = np.sqrt(((p - p.mean(1, keepdims=True)) ** 2).sum(-1).mean(-1))
            rel = np.sqrt((e ** 2).mean(-1)) / extent
            frame += np.minimum(np.where(r2 > 0, rel, 1.0), 0.05) ** 2
        total += frame / max(len(s.spheres), 1)
    return total


def _error(surf_list, fov, g, aspect) -> np.ndarray:
    fov, g = np.atleast_1d(np.asarray(fov, float)), np.atleast_1d(np.asarray(g, float))
    fov, g = np.broadcast_arrays(fov, g)
    ty = np.tan(np.radians(fov.ravel()) / 2.0)
    g = g.ravel()
    err = (_plane_error(surf_list, ty, g, aspect) / PLANE_SIGMA_DEGREES ** 2
           + _sphere_error(surf_list, ty, g, aspect) / SPHERE_SIGMA ** 2)
    return err.reshape(fov.shape)


def _keep_spheres(surf_list, aspect):
    """Drop curved regions that no sphere fits under any FOV and far plane (creases, cylinders, characters)."""
    fovs = np.linspace(20.0, 120.0, 26)
    gs = np.array([0.0, 1e-4, 1e-3, 1e-2])
    fg, gg = np.meshgrid(fovs, gs)
    for s in surf_list:
        kept = []
        for sph in s.spheres:
            one = _Surfaces(np.zeros((0, 3)), np.zeros(0), [], [sph], s.valid)
            e = _sphere_error([one], np.tan(np.radians(fg.ravel()) / 2), gg.ravel(), aspect)
            if np.sqrt(e.min()) < 0.01:
                kept.append(sph)
        s.spheres = kept


def _search(surf_list, aspect, fov_given: float | None):
    """Best (FOV, 1/far) and the error surface's profiles through it."""
    fovs = np.array([fov_given]) if fov_given else np.arange(FOV_RANGE[0], FOV_RANGE[1] + 1e-9, 2.0)
    gs = np.concatenate([[0.0], np.geomspace(1e-7, 0.05, 45)])
    fg, gg = np.meshgrid(fovs, gs)
    err = _error(surf_list, fg, gg, aspect)
    i, j = np.unravel_index(np.argmin(err), err.shape)
    fov, g = fovs[j], gs[i]
    # refine on two finer local grids (FOV and 1 / far trade off along a valley: 1-D scans stall in it)
    for fov_half, fov_step, g_span in ((3.0, 0.1, 4.0), (0.15, 0.01, 1.25)):
        fl = np.array([fov]) if fov_given else np.clip(np.arange(fov - fov_half, fov + fov_half + 1e-9, fov_step),
                                                        *FOV_RANGE)
        gl = np.unique(np.concatenate([[0.0], g * np.geomspace(1.0 / g_span, g_span, 41) if g > 0 else
                                       np.geomspace(1e-8, 1e-2, 41)]))
        fg, gg = np.meshgrid(fl, gl)
        e = _error(surf_list, fg, gg, aspect)
        i, j = np.unravel_index(np.argmin(e), e.shape)
        fov, g = fl[j], gl[i]
    best = float(_error(surf_list, fov, g, aspect)[0])
    fl = np.arange(FOV_RANGE[0], FOV_RANGE[1] + 1e-9, 0.25)
    fov_profile = (fl, _error(surf_list, fl, np.full(len(fl), g), aspect))
    gl = np.concatenate([[0.0], np.geomspace(1e-8, 0.05, 400)])
    g_profile = (gl, _error(surf_list, np.full(len(gl), fov), gl, aspect))
    return float(fov), float(g), best, fov_profile, g_profile


def _interval(profile, best):
    xs, es = profile
    inside = xs[es <= best + max(1.0, 0.25 * best)]
    return (float(inside.min()), float(inside.max())) if inside.size else None


# -------------------------------------------------------------------------------------------------------------
# The whole calibration

def _frame_flags(frame: Frame) -> tuple[dict[str, Finding], np.ndarray, _Surfaces, np.ndarray]:
    raw = np.asarray(frame.depth, np.float64)
    if raw.ndim != 2 or frame.colour.shape[:2] != raw.shape:
        raise CaptureError(f"{frame.name}: colour and depth must be images of one size")
    found = _flips(raw, frame.colour)
    ud = found[f"reshade_depth.{FLAG_KEYS['upside_down']}"].value or 0
    mi = found[f"reshade_depth.{FLAG_KEYS['mirrored']}"].value or 0
    r = _orient(raw, ud, mi)
    # Reversed: sky and the far field sit at 1 in standard depth, at 0 in reversed.
    lo = float((r < 0.5).mean())
    rev = int(lo > 0.5)
    share = lo if rev else 1.0 - lo
    found[f"reshade_depth.{FLAG_KEYS['reversed']}"] = Finding(
        rev, 2.0 * share - 1.0, f"{100 * share:.1f} % of depth values lie {'below' if rev else 'above'} 0.5: "
                                f"depth {'falls' if rev else 'rises'} with distance")
    # Logarithmic: the affine fit of inverse depth over the planes, under both decodings, against what float32
    # rounding of the raw values alone leaves (a step's variance is ulp^2 / 12).
    w_lin = inverse_depth(r, rev, False)
    lin_planes = _plane_masks(r, w_lin)
    masks = lin_planes[0]
    h, wd = r.shape
    x, y = _ndc(h, wd)
    w_log = inverse_depth(r, rev, True)
    ulp2 = np.spacing(np.abs(r).astype(np.float32)).astype(np.float64) ** 2
    res_lin = sum(m.sum() * _fit_plane(w_lin, x, y, m)[1] ** 2 for m in masks)
    res_log = sum(m.sum() * _fit_plane(w_log, x, y, m)[1] ** 2 for m in masks)
    rounding = sum(ulp2[m].sum() / 12.0 for m in masks)
    key = f"reshade_depth.{FLAG_KEYS['logarithmic']}"
    hi_res = max(res_lin, res_log)
    ratio = min(res_lin, res_log) / hi_res if hi_res > 0 else 1.0
    if not masks or ratio > 0.5 or hi_res < 25.0 * rounding:
        valid = w_lin > 1e-7
        q = w_log[valid] / w_lin[valid]
        spread = float(q.max() / q.min() - 1.0) if q.size else 0.0
        why = (f"the {len(masks)} planes fit equally well with and without ReShade's logarithmic decoding "
               "(planes facing the camera do)")
        if spread <= 1e-3:
            found[key] = Finding(0, 1.0, f"{why}; on this frame both decodings give the same depth up to a scale "
                                         f"(within {100 * spread:.2g} %), so ReShade's default 0 is kept",
                                 immaterial=True)
        else:
            found[key] = Finding(None, 1.0 - ratio, why)
    else:
        log = int(res_log < res_lin)
        found[key] = Finding(log, min(1.0, (1.0 - ratio) / 0.9),
                             f"inverse depth is affine on {len(masks)} planes {1 / ratio:.3g}x more closely "
                             f"{'with' if log else 'without'} the logarithmic decoding")
    w = w_log if found[key].value else w_lin
    return found, r, _surfaces(r, w, None if found[key].value else lin_planes), w


def _shared(per, surf_list, aspect, fov, n_frames):
    """The FOV and far plane the frames share: (findings, best FOV or None, 1 / far or None)."""
    n_planes = sum(len(s.planes) for s in surf_list)
    n_spheres = sum(len(s.spheres) for s in surf_list)
    shared: dict[str, Finding] = {}
    if n_planes < 2 and not n_spheres:
        reason = (f"{n_planes} plane{'s' if n_planes != 1 else ''} and no sphere in {n_frames} "
                  f"frame{'s' if n_frames > 1 else ''}: no angle to measure")
        shared["camera.fov_y_degrees"] = Finding(fov, 1.0 if fov else 0.0, "given" if fov else reason)
        shared[f"reshade_depth.{FAR_KEY}"] = Finding(None, 0.0, reason)
        g = None
        best_fov = fov
    else:
        best_fov, g, best, fov_prof, g_prof = _search(surf_list, aspect, fov)
        evidence = (f"{n_planes} planes at right angles or parallel"
                    + (f" and {n_spheres} sphere{'s' if n_spheres > 1 else ''}" if n_spheres else "")
                    + f", residual {math.sqrt(best):.2g} tolerance units")
        if fov:
            shared["camera.fov_y_degrees"] = Finding(fov, 1.0, "given")
        else:
            iv = _interval(fov_prof, best)
            half = (iv[1] - iv[0]) / 2 if iv else math.inf
            if half > FOV_UNKNOWN_HALF_WIDTH or iv[0] <= FOV_RANGE[0] or iv[1] >= FOV_RANGE[1]:
                axes = _axis_aligned(surf_list, best_fov, g, aspect)
                why = ("every plane faces along a view axis and no sphere is seen: scaling x and y maps the scene "
                       "onto another valid one, so its angles do not depend on the FOV" if axes and not n_spheres
                       else "the angles of the planes and spheres barely change with the FOV")
                shared["camera.fov_y_degrees"] = Finding(None, 0.0, f"{why} (from {FOV_RANGE[0]:g} to "
                                                         f"{FOV_RANGE[1]:g} degrees: within "
                                                         f"{iv[0]:g}-{iv[1]:g})" if iv else why, iv)
                best_fov = None
            else:
                shared["camera.fov_y_degrees"] = Finding(round(best_fov, 2), max(0.0, 1.0 - half / 10.0),
                                                         evidence, iv)
        giv = _interval(g_prof, best)
        # What an error in 1 / far costs: near / z shifts by it, so z is off by that over near / z. The far
        # pixels (the 10th percentile of near / z) bound what matters.
        w_far = float(np.percentile(np.concatenate([p[3][p[2].valid] for p in per]), 10))
        if giv is None:
            shared[f"reshade_depth.{FAR_KEY}"] = Finding(None, 0.0, "no far plane fits the angles")
        elif giv[0] <= 0.0 and giv[1] / w_far <= 0.01:
            lower = 1.0 / giv[1] if giv[1] > 0 else math.inf
            shared[f"reshade_depth.{FAR_KEY}"] = Finding(
                INFINITE_FAR, 1.0 - 100.0 * giv[1] / w_far,
                f"no finite far plane is measurable: any setting of {lower:.3g} or more fits the angles, and "
                f"keeps the far pixels' depth within {100 * giv[1] / w_far:.2g} %", (lower, math.inf))
        elif giv[0] <= 0.0:
            shared[f"reshade_depth.{FAR_KEY}"] = Finding(
                None, 0.0, f"the angles fit every far-plane setting of {1 / giv[1]:.3g} or more, which would "
                           f"change the far pixels' depth by up to {100 * giv[1] / w_far:.2g} %: they do not "
                           "measure it (planes that all contain the view direction, or too few at right angles)",
                (1.0 / giv[1], math.inf))
        else:
            far = 1.0 / g
            span = (1.0 / giv[1], 1.0 / giv[0])
            rel = (span[1] - span[0]) / (2.0 * far)
            shared[f"reshade_depth.{FAR_KEY}"] = Finding(float(f"{far:.4g}"), max(0.0, 1.0 - rel), evidence,
                                                         span)
        if best_fov is None:
            g = g if giv is not None else None
    return shared, best_fov, g


def calibrate(frames: list[Frame], eye_height: float | None = None,
              known_distance: tuple[float, float, float] | None = None, fov: float | None = None,
              progress=None, near: float | None = None) -> Calibration:
    """Infer every frame's depth settings, and the FOV, far plane and near plane the frames share (one game,
    one camera). `known_distance`: (x pixel, y pixel, view depth) of one frame, the first; `fov`: a vertical
    FOV the user knows, in degrees, used instead of inferred; `near`: the near plane the user knows (an
    engine's default: Unreal's 10 cm, Unity's 0.3 m), which with `eye_height` gives the FOV from the floor where
    the angles cannot."""
    if not frames:
        raise CaptureError("calibrate needs at least one frame")
    shapes = {f.depth.shape for f in frames}
    if len(shapes) > 1:
        raise CaptureError("calibrate's frames must share one size (one game, one resolution)")
    h, wd = frames[0].depth.shape
    aspect = wd / h
    out = Calibration()
    per = []
    for f in frames:
        if progress:
            progress(f"{f.name}: depth flags")
        found, r, surf, w = _frame_flags(f)
        out.frames[f.name] = found
        per.append((found, r, surf, w))
    surf_list = [p[2] for p in per]
    if progress:
        progress("field of view and far plane")
    _keep_spheres(surf_list, aspect)
    shared, best_fov, g = _shared(per, surf_list, aspect, fov, len(frames))
    out.evidence = {"per": per, "surfaces": surf_list, "aspect": aspect, "frames": frames}
    if len(frames) > 1:
        _check_agreement(shared, per, aspect, fov, [f.name for f in frames])
        best_fov = best_fov if shared["camera.fov_y_degrees"].value is not None else None
        g = g if shared[f"reshade_depth.{FAR_KEY}"].value is not None else None
    if near is not None and eye_height is not None and best_fov is None and not fov:
        found = _fov_from_floor(per, g or 0.0, aspect, eye_height, near)
        if found is not None:
            best_fov = found.value
            shared["camera.fov_y_degrees"] = found
    # Near plane: one known length (or given).
    near = (Finding(near, 1.0, "given") if near is not None else
            _near(per, frames, best_fov, g, aspect, eye_height, known_distance))
    for name in out.frames:
        out.frames[name].update(shared)
        out.frames[name]["camera.near"] = near
        fv, nv = shared[f"reshade_depth.{FAR_KEY}"].value, near.value
        if fv is not None and nv is not None and fv != INFINITE_FAR:
            out.frames[name]["camera.far"] = Finding(float(f"{fv * nv:.4g}"), min(near.confidence, shared[
                f"reshade_depth.{FAR_KEY}"].confidence), "near plane x far-plane setting")
    return out


def _fov_from_floor(per, g: float, aspect: float, eye_height: float, near: float) -> Finding | None:
    """The FOV from the floor plane when the eye height and the near plane are both known. On a plane at
    distance d with unit normal m, near / z = (near / d) (m_x tx x + m_y ty y + m_z), so its fitted
    coefficients (p, q, r) give m_x = p d / (near tx), m_y = q d / (near ty), m_z = r d / near, and |m| = 1
    fixes ty: ty^2 = ((p / aspect)^2 + q^2) (d / near)^2 / (1 - (r d / near)^2). The floor is the largest plane
    whose normal, so found, is within 30 degrees of view-space up with the camera above it."""
    k = eye_height / near
    estimates = []
    for _, _, s, _ in per:
        best = None
        for j in range(len(s.planes)):
            a, b, c = s.planes[j]
            pq = np.array([(1 - g) * a, (1 - g) * b, (1 - g) * c + g])
            denom = 1.0 - (pq[2] * k) ** 2
            if denom <= 0:
                continue
            ty = math.sqrt(((pq[0] / aspect) ** 2 + pq[1] ** 2) * k * k / denom)
            if not ty > 0:
                continue
            m_y = pq[1] * k / ty
            fov = math.degrees(2 * math.atan(ty))
            # the camera is on the side of -(p, q, r): a floor below it has -m_y up
            if -m_y > math.cos(math.radians(30.0)) and FOV_RANGE[0] <= fov <= FOV_RANGE[1]:
                if best is None or s.plane_pixels[j] > best[1]:
                    best = (fov, s.plane_pixels[j])
        if best:
            estimates.append(best[0])
    if not estimates:
        return None
    fov = float(np.median(estimates))
    spread = float(np.ptp(estimates)) if len(estimates) > 1 else 0.0
    return Finding(round(fov, 2), 0.9 if spread < 1.0 else 0.5,
                   f"from the floor plane with the eye height {eye_height:g} and the near plane {near:g} given "
                   f"({len(estimates)} frame{'s' if len(estimates) > 1 else ''}"
                   + (f", spread {spread:.2g} degrees" if len(estimates) > 1 else "") + ")")


def _check_agreement(shared, per, aspect, fov, names) -> None:
    """Frames of one game share the FOV and far plane: where two frames alone give intervals that do not
    overlap, the joint value is no measurement (frames of two games, or a zoom), and becomes unknown."""
    alone = [_shared([p], [p[2]], aspect, fov, 1)[0] for p in per]
    for key in ("camera.fov_y_degrees", f"reshade_depth.{FAR_KEY}"):
        if shared[key].value is None or (key == "camera.fov_y_degrees" and fov):
            continue
        got = [(n, a[key]) for n, a in zip(names, alone, strict=True) if a[key].value is not None and a[key].interval]
        for i, (n1, f1) in enumerate(got):
            for n2, f2 in got[i + 1:]:
                (a1, b1), (a2, b2) = f1.interval, f2.interval
                if b1 < a2 or b2 < a1:
                    shared[key] = Finding(None, 0.0, f"the frames disagree: {n1} alone gives {f1.value:g} "
                                                     f"[{a1:.4g}, {b1:.4g}], {n2} {f2.value:g} [{a2:.4g}, "
                                                     f"{b2:.4g}] (frames of one game and one camera share it)")
                    break
            if shared[key].value is None:
                break


def _axis_aligned(surf_list, fov, g, aspect) -> bool:
    """Whether every plane's normal lies within 1 degree of a view axis."""
    for s in surf_list:
        if len(s.planes):
            n = _normals(s.planes, np.array([math.tan(math.radians(fov) / 2)]), np.array([g]), aspect)[0]
            if (np.abs(n).max(-1) < math.cos(math.radians(1.0))).any():
                return False
    return True


def _near(per, frames, fov, g, aspect, eye_height, known_distance) -> Finding:
    if known_distance is not None:
        px, py, dist = known_distance
        w = per[0][3]
        h, wd = w.shape
        ix, iy = int(px), int(py)
        if not (0 <= ix < wd and 0 <= iy < h):
            raise CaptureError(f"--known-distance: pixel ({px:g}, {py:g}) is outside the {wd}x{h} frame")
        gg = g or 0.0
        wt = (1.0 - gg) * w[iy, ix] + gg
        if w[iy, ix] <= 1e-7:
            raise CaptureError(f"--known-distance: pixel ({ix}, {iy}) of {frames[0].name} shows sky")
        return Finding(float(f"{dist * wt:.4g}"), 1.0 if g is not None else 0.5,
                       f"view depth {dist:g} at pixel ({ix}, {iy}) of {frames[0].name}")
    if eye_height is None:
        return Finding(None, 0.0, "geometry has no scale: give --eye-height or --known-distance")
    if fov is None or g is None:
        return Finding(None, 0.0, "the eye height gives the near plane only with the FOV and far plane known "
                                  "(--fov, or --known-distance instead)")
    estimates = []
    ty = math.tan(math.radians(fov) / 2)
    for _, _, s, _ in per:
        best = None
        for k in range(len(s.planes)):
            a, b, c = s.planes[k]
            v = np.array([(1 - g) * a / (ty * aspect), (1 - g) * b / ty, (1 - g) * c + g])
            length = np.linalg.norm(v)
            # On the plane v . P = 1 (P in near units), so the camera, at 0, is on the side of -v, at 1 / |v|:
            # a floor below the camera has -v pointing up, within 30 degrees of view-space up.
            if -v[1] / length > math.cos(math.radians(30.0)):
                if best is None or s.plane_pixels[k] > best[1]:
                    best = (1.0 / length, s.plane_pixels[k])
        if best:
            estimates.append(best[0])
    if not estimates:
        return Finding(None, 0.0, "no floor plane (one facing up, below the camera) is seen")
    dist = float(np.median(estimates))
    return Finding(float(f"{eye_height / dist:.4g}"), 0.9, f"eye height {eye_height:g} over the floor plane, "
                                                           f"{dist:.4g} near planes below the camera")


# -------------------------------------------------------------------------------------------------------------
# Frames in, capture.json out

def load_frame(folder) -> Frame:
    """A capture folder's raw depth and colour; its camera and depth settings may be missing."""
    from .format import load_capture
    cap = load_capture(folder, require_camera=False)
    return Frame(cap.name, cap.depth, cap.colour)


def write_into_capture(folder, found: dict[str, Finding]) -> list[str]:
    """Fill the known values into the capture's capture.json (atomically; every other key kept) and say what
    changed. Unknown values leave what the file holds."""
    import json
    from pathlib import Path

    from ..io import write_text
    from .format import read_json, read_metadata
    path = Path(folder) / "capture.json"
    read_metadata(Path(folder), require_camera=False)  # a damaged file is reported, not rewritten
    meta = read_json(path, "capture metadata")
    changes = []
    for key, f in found.items():
        if f.value is None:
            continue
        section, k = key.split(".", 1)
        sec = meta.setdefault(section, {})
        if sec.get(k) != f.value:
            changes.append(f"{key}: {sec.get(k, '(none)')} -> {f.value}")
            sec[k] = f.value
    if changes:
        write_text(path, json.dumps(meta, indent=2) + "\n")
    return changes


# -------------------------------------------------------------------------------------------------------------
# The evidence, drawn

def plot(result: Calibration, path) -> None:
    """One row per frame: the colour; the planes it found (one colour each) and the sphere candidates it kept
    (white); the colour edges (green) over the depth's edges and creases (magenta) in the orientation found.
    Below: the angle error against the vertical FOV at the far plane found, with the FOV's interval."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_write, to_srgb
    ev = result.evidence
    per, surfaces, aspect, frames = ev["per"], ev["surfaces"], ev["aspect"], ev["frames"]
    n = len(frames)
    fig, axes = plt.subplots(n + 1, 3, figsize=(12, 2.6 * (n + 1)), squeeze=False)
    rng = np.random.default_rng(1)
    for i, (frame, (_, r, surf, _w)) in enumerate(zip(frames, per, strict=True)):
        colour = np.asarray(frame.colour[..., :3], np.float64)
        if colour.max() > 1.0 + 1e-6:  # HDR (linear) colour: tone mapped for the eye
            colour = to_srgb(colour / (1.0 + colour))
        colour = np.clip(colour, 0, 1)
        axes[i][0].imshow(colour)
        axes[i][0].set_title(frame.name, fontsize=9)
        labels = np.zeros(r.shape + (3,))
        for m in surf.plane_masks:
            labels[m] = rng.uniform(0.25, 1.0, 3)
        h, wd = r.shape
        for x, y, _ in surf.spheres:
            cols = np.clip(((x + 1) * wd / 2).astype(int), 0, wd - 1)
            rows = np.clip(((1 - y) * h / 2).astype(int), 0, h - 1)
            labels[rows, cols] = 1.0
        axes[i][1].imshow(labels)
        axes[i][1].set_title(f"{len(surf.plane_masks)} planes, {len(surf.spheres)} spheres", fontsize=9)
        overlay = np.zeros(r.shape + (3,))
        overlay[_depth_features(r)] = (0.9, 0.2, 0.9)
        overlay[_colour_edges(frame.colour)] += (0.0, 0.8, 0.0)
        axes[i][2].imshow(np.clip(overlay, 0, 1))
        axes[i][2].set_title("depth edges and creases (magenta), colour edges (green), both (white)", fontsize=9)
        for a in axes[i]:
            a.set_xticks([])
            a.set_yticks([])
    first = next(iter(result.frames.values()))
    fov_f, far_f = first["camera.fov_y_degrees"], first[f"reshade_depth.{FAR_KEY}"]
    g = 0.0 if far_f.value is None or far_f.value >= INFINITE_FAR else 1.0 / far_f.value
    fl = np.arange(FOV_RANGE[0], FOV_RANGE[1] + 1e-9, 0.5)
    ax = plt.subplot2grid((n + 1, 3), (n, 0), colspan=3, fig=fig)
    for a in axes[n]:
        a.remove()
    if any(len(s.planes) > 1 or s.spheres for s in surfaces):
        err = _error(surfaces, fl, np.full(len(fl), g), aspect)
        ax.plot(fl, err, color="k", lw=1)
        ax.set_yscale("symlog", linthresh=1.0)
        if fov_f.interval:
            ax.axvspan(*fov_f.interval, color="tab:blue", alpha=0.2)
        if fov_f.value is not None:
            ax.axvline(fov_f.value, color="tab:blue", lw=1)
    ax.set_xlabel("vertical FOV (degrees)")
    ax.set_ylabel("angle error (tolerance units)")
    ax.set_title(f"FOV {fov_f.value if fov_f.value is not None else 'unknown'}; far plane "
                 f"{far_f.value if far_f.value is not None else 'unknown'}", fontsize=9)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp, dpi=90, format="png"))
    plt.close(fig)


# -------------------------------------------------------------------------------------------------------------
# The figures README quotes: `python -m harness.capture.calibrate [CAPTURES_DIR]`

CONVENTIONS_TRIED = ("standard", "reversed", "reversed-infinite", "logarithmic", "upside-down", "mirrored")


def reencode(z: np.ndarray, near: float, far: float, convention: str) -> tuple[np.ndarray, dict]:
    """View depth as a game of another convention would store it (synth's encoder; mirrored: reversed depth
    flipped left to right)."""
    from .synth import encode_depth
    if convention == "mirrored":
        raw, settings = encode_depth(z, near, far, "reversed")
        settings[FLAG_KEYS["mirrored"]] = 1
        return raw[:, ::-1].copy(), settings
    return encode_depth(z, near, far, convention)


def measure_bundled(root) -> dict:
    """Every capture under `root` in its own convention and in each of CONVENTIONS_TRIED, its settings ignored,
    with the true eye height (the floor of its scene description); and each once more with the true near plane."""
    import json
    import time
    from pathlib import Path

    from .format import find_captures, load_capture
    root = Path(root)
    st = {"frames": 0, "flags": 0, "exact": 0, "immaterial": 0, "unknown": 0, "wrong": 0, "fov": 0, "fov_err": 0.0,
          "fov_captures": 0, "far": 0, "far_err": 0.0, "near": 0, "near_err": 0.0, "fov_with_near": 0,
          "fov_with_near_err": 0.0, "captures": 0, "seconds": []}
    for folder in find_captures(root):
        cap = load_capture(folder)
        scene = json.loads((root / "scenes" / f"{cap.name}.json").read_text())
        floors = [o for o in scene["objects"] if o["type"] == "plane" and o["normal"] == [0, 1, 0]]
        eye = -floors[0]["offset"] if floors else None
        near, far, fov = cap.camera["near"], cap.camera["far"], cap.camera["fov_y_degrees"]
        z = view_depth(cap.depth, cap.reshade_depth, near)
        st["captures"] += 1
        for conv in ("own", *CONVENTIONS_TRIED):
            raw, truth = (cap.depth, cap.reshade_depth) if conv == "own" else reencode(z, near, far, conv)
            t0 = time.perf_counter()
            found = calibrate([Frame(cap.name, raw, cap.colour)], eye_height=eye).frames[cap.name]
            st["seconds"].append(time.perf_counter() - t0)
            st["frames"] += 1
            flags = {}
            for k in FLAG_KEYS.values():
                f, want = found[f"reshade_depth.{k}"], truth.get(k, 1 if k == FLAG_KEYS["reversed"] else 0)
                st["flags"] += 1
                key = ("unknown" if f.value is None else "immaterial" if f.immaterial else
                       "exact" if f.value == want else "wrong")
                st[key] += 1
                flags[k] = f.value
            fv = found["camera.fov_y_degrees"].value
            if fv is not None:
                st["fov"] += 1
                st["fov_err"] = max(st["fov_err"], abs(fv - fov))
                st["fov_captures"] += conv == "own"
            fp = found[f"reshade_depth.{FAR_KEY}"].value
            if fp is not None:
                mine, theirs = view_depth(raw, {**flags, FAR_KEY: fp}, near), view_depth(raw, truth, near)
                m = np.isfinite(mine) & np.isfinite(theirs)
                st["far"] += 1
                st["far_err"] = max(st["far_err"], float(np.percentile(np.abs(mine[m] / theirs[m] - 1), 99)))
            nv = found["camera.near"].value
            if nv is not None:
                st["near"] += 1
                st["near_err"] = max(st["near_err"], abs(nv / near - 1))
        with_near = calibrate([Frame(cap.name, cap.depth, cap.colour)], eye_height=eye, near=near).frames[cap.name]
        fv = with_near["camera.fov_y_degrees"].value
        if fv is not None:
            st["fov_with_near"] += 1
            st["fov_with_near_err"] = max(st["fov_with_near_err"], abs(fv - fov))
    return st


if __name__ == "__main__":
    import sys
    s = measure_bundled(sys.argv[1] if len(sys.argv) > 1 else "captures")
    print(f"{s['frames']} frames of {s['captures']} captures, {float(np.median(s['seconds'])):.2f} s per frame "
          f"(median)")
    print(f"depth flags: {s['flags']}: {s['exact']} exact, {s['immaterial']} immaterial, {s['unknown']} unknown, "
          f"{s['wrong']} wrong")
    print(f"FOV: {s['fov']} frames ({s['fov_captures']} captures), at most {s['fov_err']:.3g} degrees off")
    print(f"far plane: {s['far']} frames, view depth within {100 * s['far_err']:.2g} % (99th percentile)")
    print(f"near plane from the eye height: {s['near']} frames, within {100 * s['near_err']:.2g} %")
    print(f"FOV with the true near plane too: {s['fov_with_near']} of {s['captures']} captures, at most "
          f"{s['fov_with_near_err']:.3g} degrees off")
