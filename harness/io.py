"""Files: the one way the harness writes a file (atomically), reads and writes images, and converts between
sRGB and linear light.

Every file is written to a temporary sibling first and renamed over its target, so that a reader (or an
interrupted run) never sees half a file. Images go through OpenImageIO, except the EXRs of a capture, which
OpenEXR writes: OpenImageIO stamps the time into every EXR, and a capture rendered twice must be the same
bytes.
"""
from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .errors import HarnessError

# -------------------------------------------------------------------------------------------------------------
# Writing files


def atomic_write(path: str | Path, write: Callable[[str], object]) -> Path:
    """Call `write(tmp)` with the name of a temporary file beside `path` (same suffix, so that writers choosing
    a format by extension choose the right one), then rename it over `path` with mode 0644. The folder is
    created when missing; on any failure the temporary file is removed and `path` is left as it was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(tmp)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def write_text(path: str | Path, text: str) -> Path:
    """`text` as UTF-8, its newlines as they are, atomically."""
    def write(tmp: str) -> None:
        with open(tmp, "w", encoding="utf-8", newline="") as f:
            f.write(text)
    return atomic_write(path, write)


def write_bytes(path: str | Path, data: bytes) -> Path:
    return atomic_write(path, lambda tmp: Path(tmp).write_bytes(data))


# -------------------------------------------------------------------------------------------------------------
# Images


@dataclass
class Image:
    pixels: np.ndarray   # (H, W, C) float32
    channels: list[str]  # channel names as stored
    pixel_type: str      # as stored: "half", "float", "uint8", ...


def read_image(path: str | Path, error: type[HarnessError] = HarnessError, max_pixels: int | None = None) -> Image:
    """Any image OpenImageIO reads, as float32 pixels. Failures raise `error` naming the file: missing,
    unreadable, larger than `max_pixels` (checked from the header, before any pixel is allocated), or
    truncated."""
    import OpenImageIO as oiio
    if not Path(path).is_file():
        raise error(f"{path}: missing")
    inp = oiio.ImageInput.open(str(path))
    if inp is None:
        raise error(f"{path}: not a readable image ({oiio.geterror()})")
    try:
        spec = inp.spec()
        if spec.width < 1 or spec.height < 1 or (max_pixels is not None and spec.width * spec.height > max_pixels):
            raise error(f"{path}: image size {spec.width}x{spec.height} is out of range")
        data = inp.read_image(format="float")
        err = inp.geterror()
    finally:
        inp.close()
    if data is None or err:
        raise error(f"{path}: truncated or corrupt pixel data ({err or 'read failed'})")
    pixels = np.asarray(data, np.float32).reshape(spec.height, spec.width, -1)
    return Image(pixels, list(spec.channelnames), str(spec.format))


def write_image(path: str | Path, data: np.ndarray, pixel_type: str = "float") -> None:
    """PNG: 8-bit, clamped (the values as an SDR display shows them; two channels get a zero third, more than
    three keep the first three). Any other extension (EXR): lossless ZIP, with `pixel_type` "float" (32-bit),
    "half", or "auto": half floats where they hold the data (colour, normals, lighting), 32-bit floats for
    single-channel data such as view depth, whose far values exceed half's range, and for any value beyond
    60000."""
    import OpenImageIO as oiio
    path = Path(path)
    data = np.ascontiguousarray(data, np.float32)
    if data.ndim == 2:
        data = data[..., None]
    if path.suffix == ".png":
        if data.shape[2] == 2:
            data = np.concatenate([data, np.zeros_like(data[..., :1])], axis=2)
        data = np.clip(np.nan_to_num(data[..., :3] if data.shape[2] >= 3 else data), 0, 1)
        data = np.rint(data * 255).astype(np.uint8)
        fmt = "uint8"
    elif pixel_type == "auto":
        fmt = "float" if data.shape[2] == 1 or np.abs(np.nan_to_num(data)).max() > 60000 else "half"
    elif pixel_type in ("float", "half"):
        fmt = pixel_type
    else:
        raise ValueError(f"pixel_type {pixel_type!r}: float, half or auto")

    def write(tmp: str) -> None:
        spec = oiio.ImageSpec(data.shape[1], data.shape[0], data.shape[2], fmt)
        if fmt != "uint8":
            spec.attribute("compression", "zip")
        out = oiio.ImageOutput.create(tmp)  # by extension: the temporary name keeps it
        if out is None or not out.open(tmp, spec):
            raise HarnessError(f"{path}: cannot write ({oiio.geterror()})")
        ok = out.write_image(data)
        out.close()
        if not ok:
            raise HarnessError(f"{path}: cannot write ({out.geterror()})")
    atomic_write(path, write)


def write_exr(path: str | Path, channels: dict[str, np.ndarray]) -> None:
    """A scanline EXR, ZIP-compressed, with these named channels (each (H, W), in the type to store: float16
    or float32), through OpenEXR: no time stamp, so the same pixels give the same bytes."""
    import OpenEXR
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    pixels = {name: np.ascontiguousarray(c) for name, c in channels.items()}
    atomic_write(path, lambda tmp: OpenEXR.File(header, pixels).write(tmp))


# -------------------------------------------------------------------------------------------------------------
# sRGB (IEC 61966-2-1): values clamped to [0, 1], float32 out


# Rec. 709 luminance weights of linear RGB (what SSILVB/Composite.fxh's SSILVB_LUMA is in the shader).
LUMA = np.array([0.2126, 0.7152, 0.0722])


def to_linear(srgb: np.ndarray) -> np.ndarray:
    c = np.clip(srgb, 0, 1)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def to_srgb(linear: np.ndarray) -> np.ndarray:
    c = np.clip(linear, 0, 1)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055).astype(np.float32)
