"""`ssilvb capture import`: captures from the frames ReShade add-ons already save.

IMPORTERS holds one entry per add-on (its help text says what it saves); the command line takes its choices
and help from there, so an importer is added in this file alone.

None of these record the metadata a capture needs (FOV, depth convention): it comes from flags.
Linearised depth is turned back into standard hardware depth for the far plane given, so that the capture
decodes with RESHADE_DEPTH_INPUT_IS_REVERSED=0 and that far plane.
"""
from __future__ import annotations

import math
import shutil
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import CaptureError
from ..io import read_image
from .format import MAX_PIXELS, load_capture, read_json, write_capture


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


def depth_quantisation(depth: np.ndarray) -> str | None:
    """Why a depth image looks quantised (8-bit, or far fewer levels than pixels), or None. Hardware depth is
    24- or 32-bit: an image saved at 8 or 16 bits holds terraces, which the effect takes for steps."""
    d = np.asarray(depth)
    levels = np.unique(d[(d > 0) & (d < 1)]).size if d.size else 0
    pixels = int(((d > 0) & (d < 1)).sum())
    if pixels >= 1024 and levels <= 256:
        return (f"only {levels} distinct depth values over {pixels} pixels: 8-bit depth? Save the depth buffer "
                "as 32-bit float; AO and indirect light from terraced depth are banded")
    if pixels >= 1 << 16 and levels < pixels / 64:
        return (f"only {levels} distinct depth values over {pixels} pixels: quantised depth (16-bit?), the AO "
                "from it may be banded")
    return None


def _image_depth(depth_file: Path, meta_file: Path | None) -> tuple[np.ndarray, float | None]:
    """Depth in the first channel of an image; the add-on records no field of view."""
    return _read_image(depth_file)[..., 0], None


def _npy_depth(depth_file: Path, meta_file: Path | None) -> tuple[np.ndarray, float | None]:
    """Depth as .npy; the field of view from meta.json's fov_v_degrees, or from its fov_h_degrees at the
    depth image's aspect (tan(v / 2) = tan(h / 2) * height / width), when given."""
    depth, fov = _read_npy(depth_file), None
    if meta_file is not None:
        meta = read_json(Path(meta_file), "reshade_cv metadata")
        meta = meta if isinstance(meta, dict) else {}
        v, h = meta.get("fov_v_degrees"), meta.get("fov_h_degrees")
        for key, val in (("fov_v_degrees", v), ("fov_h_degrees", h)):
            if val is not None and not (isinstance(val, (int, float)) and not isinstance(val, bool)
                                        and 1 <= val <= 179):
                raise CaptureError(f"{meta_file}: {key} must be a number of degrees from 1 to 179, got {val!r}")
        if v is not None:
            fov = float(v)
        elif h is not None:
            rows, cols = depth.shape
            fov = math.degrees(2 * math.atan(math.tan(math.radians(h) / 2) * rows / cols))
    return depth, fov


def _raw_depth(depth, far_plane, depth_mode, reversed_depth, upside_down):
    """Depth as the game's buffer held it: its convention comes from the flags."""
    return depth, reversed_depth, upside_down


def _frame_capture_depth(depth, far_plane, depth_mode, reversed_depth, upside_down):
    if depth_mode == "linearised":
        # The add-on saved ReShade's own linearised (and already flipped, un-reversed) depth.
        return linearised_to_standard(depth, far_plane), False, False
    return depth, reversed_depth, upside_down


def _seri14_depth(depth, far_plane, depth_mode, reversed_depth, upside_down):
    """Standard hardware depth, already flipped: the add-on linearises with a far plane of 1."""
    if reversed_depth or upside_down:
        raise CaptureError("seri14's add-on saves standard depth the right way up (it undoes reversed and upside-down "
                           "buffers itself): --reversed and --upside-down do not apply")
    return depth, False, False


@dataclass(frozen=True)
class Importer:
    help: str  # what the add-on saves, for `ssilvb capture import --help`
    read: Callable[[Path, Path | None], tuple[np.ndarray, float | None]]  # (depth, the FOV it records)
    # (depth, far plane, --depth-mode, --reversed, --upside-down) -> (standard or raw depth, reversed, upside down)
    convention: Callable[..., tuple[np.ndarray, bool, bool]]


IMPORTERS = {
    "frame-capture": Importer(
        "murchalloo/reshade-addons 99-frame_capture, depth as a 32-bit float EXR in three channels, "
        "ReShade-linearised or raw (--depth-mode), colour as BMP", _image_depth, _frame_capture_depth),
    "seri14": Importer(
        "cot6/reshade-addons addon-screenshot, depth as a float TIFF, non-linear and un-reversed (linearised with "
        "a far plane of 1: standard hardware depth), colour as PNG or BMP", _image_depth, _seri14_depth),
    "reshade-cv": Importer(
        "jasonbunk/reshade_cv, depth as .npy read without pickle, meta.json with fov_v_degrees or fov_h_degrees",
        _npy_depth, _raw_depth),
}


def import_capture(source: str, out: Path, depth_file: Path, colour_file: Path | None = None,
                   meta_file: Path | None = None, fov: float | None = None, depth_mode: str = "linearised",
                   reversed_depth: bool = False, upside_down: bool = False, far_plane: float = 1000.0,
                   near: float | None = None, overwrite: bool = False, encoding: str = "srgb",
                   warnings: list | None = None) -> Path:
    """Write a capture from an add-on's files. Without a field of view (none given, none recorded) the capture
    has no camera yet: `ssilvb calibrate CAPTURE --write-capture` infers it. `encoding`: "srgb" for an SDR
    back buffer, "linear" for an HDR (scRGB) one. `warnings` receives what the frame makes doubtful."""
    importer = IMPORTERS.get(source)
    if importer is None:
        raise CaptureError(f"unknown source {source!r} ({', '.join(IMPORTERS)})")
    if encoding not in ("srgb", "linear"):
        raise CaptureError(f"--encoding must be srgb or linear, not {encoding!r}")
    notes = [] if warnings is None else warnings
    depth, recorded_fov = importer.read(depth_file, meta_file)
    if fov is None:
        fov = recorded_fov
    if fov is None:
        notes.append(f"{depth_file}: the source records no field of view and none was given (--fov): the capture "
                     "has no camera yet; `ssilvb calibrate CAPTURE --write-capture` infers it")
    quantised = depth_quantisation(depth)
    if quantised:
        notes.append(f"{depth_file}: {quantised}")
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
    depth, is_reversed, is_upside_down = importer.convention(depth, far_plane, depth_mode, reversed_depth,
                                                             upside_down)
    settings = {"RESHADE_DEPTH_INPUT_IS_UPSIDE_DOWN": int(is_upside_down),
                "RESHADE_DEPTH_LINEARIZATION_FAR_PLANE": float(far_plane),
                "RESHADE_DEPTH_INPUT_IS_REVERSED": int(is_reversed)}
    camera = {} if fov is None else {"fov_y_degrees": float(fov)}
    if near is not None:
        camera["near"] = float(near)
    # Written beside `out` and validated there first: a capture that would fail validation is never left behind
    out = Path(out)
    if out.exists() and not overwrite:
        raise CaptureError(f"{out}: already exists (--overwrite replaces it)")
    staging = out.with_name(f".{out.name}.importing")
    shutil.rmtree(staging, ignore_errors=True)
    try:
        try:
            write_capture(staging, colour, depth, camera, settings, encoding,
                          f"imported from {source}: {depth_file.name}", require_camera=fov is not None)
            load_capture(staging, require_camera=fov is not None)
        except CaptureError as e:
            raise CaptureError(str(e).replace(str(staging), str(out))) from None
        if out.exists():
            shutil.rmtree(out)
        staging.rename(out)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return out
