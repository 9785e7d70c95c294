"""`ssilvb capture bounce CAPTURE`: where a rendered capture's one bounce of light comes from.

The `indirect` reference is the mean, over cosine-distributed directions, of the radiance the game presents at
the first surface hit (render.py). A screen-space method reads radiance from the frame alone, so of each hit it
can know only a surface the frame shows. This splits the same bounce, ray by ray, by where its first hit lies:
- visible: inside the view frustum and the first surface along its own camera ray (the frame shows it);
- hidden: inside the frustum but behind a surface the frame shows (behind a pillar, the back of a box);
- off screen: outside the frustum (behind the camera, beyond the screen's edges).
The visible share is the most of the `indirect` reference that any screen-space gather can reach, whatever
its sampling and its thickness model; (1 + bias) / visible share - 1 is a method's bias against that bound.

The rays are cosine-distributed alone (no light sampling, which render.py adds for emitters), so emitters are
found only by the rays that hit them: unbiased, and noisier per pixel, which a mean over the frame does not
notice. The bounce's total from the same rays is reported next to the reference's mean as a check: the two agree
within the noise when the capture was rendered from the scene.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import LUMA
from . import strata, synth
from .format import BOUNCE_SOURCES as SOURCES
from .format import load_capture, read_metadata, write_metadata
from .render import _game_ao, _Tracer, ensure_mitsuba
from .scene import SCENE_DIR, load_scene
from .shading import presented


@dataclass
class Bounce:
    """Means over a capture's surface pixels of the bounce's luminance from each source, and the reference's."""
    capture: str
    spp: int
    stride: int
    total: float          # all three sources, from this command's rays
    reference: float      # the capture's `indirect` reference over the same pixels
    shares: dict          # source -> its share of `total`

    def __str__(self):
        s = ", ".join(f"{k} {self.shares[k]:.3f}" for k in SOURCES)
        total = "recorded" if np.isnan(self.total) else f"bounce {self.total:.4f} against the reference's " \
                                                         f"{self.reference:.4f}"
        return f"{s} ({total}; {self.spp} directions at one pixel in {self.stride}x{self.stride})"


def frame_shows(tr, q: np.ndarray, tan_x: float, tan_y: float, near: float) -> np.ndarray:
    """Source index (0 visible, 1 hidden, 2 off screen) of view-space points q (M, 3), the camera at the
    origin looking down +z, x right, y up (synth.rays)."""
    z = q[:, 2]
    inside = (z > near) & (np.abs(q[:, 0]) <= tan_x * z) & (np.abs(q[:, 1]) <= tan_y * z)
    out = np.full(len(q), 2)
    if inside.any():
        qi = q[inside]
        dist = np.linalg.norm(qi, axis=1)
        # Unoccluded from the camera up to just before the point (a relative margin, as the renderer's 1e-4).
        seen = tr.visible(np.zeros_like(qi), qi / dist[:, None], dist * (1.0 - 1e-4) - 1e-4)
        out[inside] = np.where(seen, 0, 1)
    return out


def bounce(capture_path: str | Path, scene_path: str | Path | None = None, spp: int = 64, stride: int = 2,
           seed: int = 23, progress=None) -> Bounce:
    capture_path = Path(capture_path)
    scene_path = Path(scene_path) if scene_path else SCENE_DIR / f"{capture_path.name}.json"
    if not scene_path.is_file():
        raise CaptureError(f"{capture_path}: no scene description {scene_path} (pass --scene)")
    scene = load_scene(scene_path)
    cap = load_capture(capture_path)
    if "indirect" not in cap.references:
        raise CaptureError(f"{capture_path}: has no indirect reference to split")
    if abs(cap.reference_info["ao"]["radius"] - scene["ao_radius"]) > 1e-6:
        raise CaptureError(f"{capture_path}: its AO radius differs from {scene_path}'s: not rendered from it")
    strata.grid_side(spp)
    mi = ensure_mitsuba()
    tr = _Tracer(mi, scene["objects"])
    cam = scene["camera"]
    tan_y = math.tan(math.radians(cam["fov_y_degrees"]) / 2)
    tan_x = tan_y * cap.width / cap.height
    d = synth.rays(cap.width, cap.height, cam["fov_y_degrees"])[::stride, ::stride]
    ref = cap.references["indirect"][::stride, ::stride]
    d = d.reshape(-1, 3)
    ref = ref.reshape(-1, 3)
    dn = d / np.linalg.norm(d, axis=1, keepdims=True)
    t, n, _, _ = tr.hit(np.zeros_like(dn), dn)
    keep = np.isfinite(t) & (ref[:, 0] >= 0)  # the pixels the bench's indirect errors cover
    if not keep.any():
        raise CaptureError(f"{capture_path}: no surface pixel has an indirect reference")
    dn, t, n, ref = dn[keep], t[keep], n[keep], ref[keep]
    n = np.where((np.einsum("ij,ij->i", n, dn) > 0)[:, None], -n, n)
    Ps = dn * t[:, None] + n * 1e-4
    rng = np.random.default_rng(seed)
    dirs = strata.CosineStrata(n, spp, rng)
    sums = np.zeros(3)
    for k in range(spp):
        w = dirs.direction(k)
        th, nh, ah, eh = tr.hit(Ps, w)
        hit = np.isfinite(th)
        if not hit.any():
            continue
        q = Ps[hit] + w[hit] * th[hit, None]
        nq = np.where((np.einsum("ij,ij->i", nh[hit], w[hit]) > 0)[:, None], -nh[hit], nh[hit])
        lum = presented(scene, tr.visible, q, nq, ah[hit], eh[hit], _game_ao(scene, tr, q, nq, rng)) @ LUMA
        src = frame_shows(tr, q, tan_x, tan_y, cam["near"])
        sums += np.bincount(src, weights=lum, minlength=3)
        if progress and (k + 1) % max(1, spp // 4) == 0:
            progress(f"capture bounce {capture_path.name}: {k + 1}/{spp} directions")
    total = sums.sum()
    if total <= 0:
        raise CaptureError(f"{capture_path}: no bounce light reaches any pixel")
    n_px = len(Ps) * spp
    return Bounce(capture_path.name, spp, stride, float(total / n_px), float((ref @ LUMA).mean()),
                  {k: float(v / total) for k, v in zip(SOURCES, sums, strict=True)})


def record(capture_path: str | Path, b: Bounce):
    """Keep the shares in the capture's metadata, under its `indirect` reference (capture.json, atomically):
    the bench then reports its indirect bias against the visible share too."""
    folder = Path(capture_path)
    meta = read_metadata(folder)
    meta["references"]["indirect"]["sources"] = {
        **{k: round(v, 4) for k, v in b.shares.items()}, "rays": b.spp, "stride": b.stride}
    write_metadata(folder, meta)


def recorded(capture_path: str | Path) -> Bounce:
    """The shares a capture holds (`record`), without tracing anything."""
    cap = load_capture(capture_path)
    src = cap.reference_info.get("indirect", {}).get("sources")
    if not src:
        raise CaptureError(f"{capture_path}: capture.json records no bounce sources (run `ssilvb capture bounce "
                           f"--write {capture_path}` first)")
    ref = cap.references["indirect"]
    mask = ref[..., 0] >= 0
    return Bounce(Path(capture_path).name, src["rays"], src["stride"], float("nan"),
                  float((ref[mask] @ LUMA).mean()), {k: src[k] for k in SOURCES})


def read_records(path: str | Path) -> list[dict]:
    """Bench records (`ssilvb bench --json`), checked for what the plot reads; CaptureError names the file."""
    import json
    path = Path(path)
    try:
        recs = json.loads(path.read_text(encoding="utf-8"))
    except OSError as e:
        raise CaptureError(f"{path}: cannot be read ({e.strerror})") from None
    except (ValueError, UnicodeDecodeError) as e:
        raise CaptureError(f"{path}: not valid JSON ({e})") from None
    if not isinstance(recs, list) or not all(isinstance(r, dict) and isinstance(r.get("capture"), str)
                                             and isinstance(r.get("config"), str)
                                             and isinstance(r.get("error"), dict) for r in recs):
        raise CaptureError(f"{path}: not bench records (a list of objects with capture, config and error)")
    return recs


def plot(bounces: list[Bounce], path, records: list[dict] | None = None, configs: list[str] | None = None):
    """One bar per capture, the bounce split by source (visible at the bottom: the most a screen-space method
    can gather), and per configuration of `records` (bench records) the share it gathers, 1 + its indirect
    bias, as a marker: on the visible bar's top is the bound."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..io import atomic_write
    order = sorted(bounces, key=lambda b: b.shares["visible"])
    x = np.arange(len(order))
    fig, ax = plt.subplots(figsize=(max(7.0, 0.36 * len(order) + 2), 4.2), dpi=110)
    bottom = np.zeros(len(order))
    colours = {"visible": "#4c9a5a", "hidden": "#d9a441", "offscreen": "#b8b8b8"}
    labels = {"visible": "from surfaces the frame shows", "hidden": "from surfaces hidden behind them",
              "offscreen": "from off screen"}
    for k in SOURCES:
        v = np.array([b.shares[k] for b in order])
        ax.bar(x, v, 0.75, bottom=bottom, color=colours[k], label=labels[k])
        bottom += v
    markers = "ovs^D"
    for i, cfg in enumerate(configs or []):
        got = {r["capture"]: r["error"]["gi_bias"] for r in records or []
               if r["config"] == cfg and r["error"].get("gi_bias") is not None}
        xs = [j for j, b in enumerate(order) if b.capture in got]
        if xs:
            ax.scatter(xs, [1 + got[order[j].capture] for j in xs], marker=markers[i % len(markers)], s=26,
                       color=f"C{i}", edgecolor="black", linewidth=0.5, zorder=3,
                       label=f"{cfg}: gathered (1 + indirect bias)")
    ax.set_xticks(x, [b.capture for b in order], rotation=60, ha="right", fontsize=8)
    ax.set_ylim(0, 1.55)  # the legend above the bars (a marker above 1 over-counts)
    ax.set_ylabel("share of the one-bounce reference")
    ax.axhline(1.0, color="grey", lw=0.8)
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    ax.set_title("Where one bounce of light comes from, and what screen-space gathering finds", fontsize=10)
    fig.tight_layout()
    atomic_write(path, lambda tmp: fig.savefig(tmp))
    plt.close(fig)
