"""`ssilvb capture import`: captures from the frames ReShade add-ons already save.

- frame-capture (murchalloo/reshade-addons, 99-frame_capture): depth as a 32-bit float EXR with depth
  replicated in three channels, ReShade-linearised by default (`--depth linearised`) or raw
  (`--depth raw`), colour as BMP.
- seri14 (cot6/reshade-addons, addon-screenshot): depth as a float TIFF, non-linear and un-reversed (the
  add-on linearises with a far plane of 1, which leaves standard hardware depth), colour as PNG or BMP.
- reshade-cv (jasonbunk/reshade_cv): depth as .npy (read without pickle), meta.json with fov_v_degrees.

None of these record the metadata a capture needs (FOV, depth convention): it comes from flags.
Linearised depth is turned back into standard hardware depth for the far plane given, so that the capture
decodes with RESHADE_DEPTH_INPUT_IS_REVERSED=0 and that far plane.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import read_image
from .format import MAX_PIXELS, read_json, write_capture

SOURCES = ("frame-capture", "seri14", "reshade-cv")


def _read_image(path: Path) -> np.ndarray:
    return read_image(path, CaptureError, MAX_PIXELS).pixels


def _read_npy(path: Path) -> np.ndarray:
    if not path.is_file():
        raise CaptureError(f"{path}: missing")
    try:
        a = np.load(path, allow_pickle=False)
    except (ValueError, OSError) as e:
        raise CaptureError(f"{path}: not a numpy array file ({e})") from None
    if a.ndim == 3 and a.shape[2] == 1:
        a = a[..., 0]
    if a.ndim != 2 or not np.issubdtype(a.dtype, np.number) or a.size > MAX_PIXELS:
        raise CaptureError(f"{path}: expected a 2-D numeric depth array, got shape {a.shape} of {a.dtype}")
    return a.astype(np.float32)


def linearised_to_standard(lin: np.ndarray, far_plane: float) -> np.ndarray:
    """ReShade's linearised depth back to standard hardware depth for far plane F:
    lin = d / (d + F (1 - d))  <=>  d = lin F / (1 - lin + lin F)."""
    lin = np.clip(lin.astype(np.float64), 0, 1)
    return (lin * far_plane / (1 - lin + lin * far_plane)).astype(np.float32)


def import_capture(source: str, out: Path, depth_file: Path, colour_file: Path | None = None,
                   meta_file: Path | None = None, fov: float | None = None, depth_mode: str = "linearised",
                   reversed_depth: bool = False, upside_down: bool = False, far_plane: float = 1000.0,
                   near: float | None = None, overwrite: bool = False) -> Path:
    if source not in SOURCES:
        raise CaptureError(f"unknown source {source!r} ({', '.join(SOURCES)})")
    if source == "reshade-cv":
        depth = _read_npy(depth_file)
        if meta_file is not None:
            meta = read_json(Path(meta_file), "reshade_cv metadata")
            v = meta.get("fov_v_degrees") if isinstance(meta, dict) else None
            if fov is None and isinstance(v, (int, float)):
                fov = float(v)
    else:
        img = _read_image(depth_file)
        depth = img[..., 0]
    if fov is None:
        raise CaptureError(f"{depth_file}: the source records no field of view: pass --fov")
    h, w = depth.shape
    if colour_file is not None:
        colour = _read_image(colour_file)
        if colour.shape[:2] != (h, w):
            raise CaptureError(f"{colour_file}: colour is {colour.shape[1]}x{colour.shape[0]}, depth is {w}x{h}")
        colour = colour[..., :3] if colour.shape[2] >= 3 else np.repeat(colour[..., :1], 3, axis=2)
    else:
        colour = np.full((h, w, 3), 0.5, np.float32)
    if not np.isfinite(depth).all():
        raise CaptureError(f"{depth_file}: holds NaN or infinite values")
    settings = {"RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN": int(upside_down),
                "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE": float(far_plane)}
    if source == "frame-capture" and depth_mode == "linearised":
        # The add-on saved ReShade's own linearised (and already flipped, un-reversed) depth.
        depth = linearised_to_standard(depth, far_plane)
        settings.update(RESHADE_DEPTH_INPUT_IS_REVERSED=0, RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=0)
    elif source == "seri14":
        settings.update(RESHADE_DEPTH_INPUT_IS_REVERSED=0, RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN=0)
    else:
        settings["RESHADE_DEPTH_INPUT_IS_REVERSED"] = int(reversed_depth)
    camera = {"fov_y_degrees": float(fov)}
    if near is not None:
        camera["near"] = float(near)
    return write_capture(out, colour, depth, camera, settings, "srgb", f"imported from {source}: {depth_file.name}",
                         overwrite)
