"""Side-by-side previews: `python -m harness.preview OUT.png A.png B.png ...` tiles images (all the same
size) left to right, three to a row, for the README and the demo. `python -m harness.preview --capture
CAPTURE OUT.png` draws a capture's thumbnail for captures/README.md: its input colour, its AO reference and
its indirect-light reference (scaled so that its 99th percentile is white; black where no surface). `python -m
harness.preview --ao-errors CAPTURE OUT.png AO.exr ...` draws, in one row, the capture's AO reference, each AO
texture's signed error against it, and where each texture after the first is closer to the reference than the first
or further from it (the README's comparisons of one option against another)."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .errors import HarnessError
from .io import read_image, to_srgb, write_image


def tile(images: list[Path], out: Path, gap: int = 4, columns: int = 3) -> None:
    arrays = []
    for p in images:
        a = read_image(p).pixels
        arrays.append(a[..., :3] if a.shape[2] >= 3 else np.repeat(a[..., :1], 3, axis=2))
    h, w = arrays[0].shape[:2]
    if any(a.shape[:2] != (h, w) for a in arrays):
        raise HarnessError("images to tile must have the same size")
    arrays += [np.ones_like(arrays[0])] * (-len(arrays) % columns)
    rows = []
    for r in range(0, len(arrays), columns):
        pad = np.ones((h, gap, 3), np.float32)
        rows.append(np.concatenate([x for a in arrays[r:r + columns] for x in (a, pad)][:-1], axis=1))
    vpad = np.ones((gap, rows[0].shape[1], 3), np.float32)
    write_image(Path(out), np.concatenate([x for row in rows for x in (row, vpad)][:-1], axis=0))


def capture_thumbnail(capture: Path, out: Path, gap: int = 4) -> None:
    from .capture import load_capture
    cap = load_capture(capture)
    colour = cap.colour if cap.colour_encoding == "srgb" else to_srgb(cap.colour)
    panels = [np.clip(colour[..., :3], 0, 1)]
    if "ao" in cap.references:
        ao = cap.references["ao"]
        panels.append(np.repeat(np.where(ao >= 0, ao, 0)[..., None], 3, axis=2))
    if "indirect" in cap.references:
        gi = cap.references["indirect"]
        surface = gi[..., 0] >= 0
        scale = float(np.percentile(gi[surface].max(axis=-1), 99)) if surface.any() else 1.0
        panels.append(np.where(surface[..., None], to_srgb(gi / max(scale, 1e-6)), 0))
    pad = np.ones((cap.height, gap, 3), np.float32)
    write_image(Path(out), np.concatenate([x for a in panels for x in (a.astype(np.float32), pad)][:-1], axis=1))


AO_ERROR_FULL = 0.1  # signed error drawn at full colour
AO_GAIN_FULL = 0.03  # change of |error| drawn at full colour


def _ao_of(path: Path) -> np.ndarray:
    """AO from a texture the effect wrote: the denoised textures keep it in alpha, single-channel images in red."""
    px = read_image(path).pixels
    return px[..., 3] if px.shape[2] == 4 else px[..., 0]


def ao_error_row(capture: Path, textures: list[Path], out: Path, gap: int = 4) -> None:
    """The capture's AO reference; each texture's AO error (red: too bright, blue: too dark, white: right; full at
    AO_ERROR_FULL); then, for each texture after the first, where its |error| is below the first's (green) or above it
    (magenta; full at AO_GAIN_FULL). Pixels without a surface stay white."""
    from .capture import load_capture
    cap = load_capture(capture)
    if "ao" not in cap.references:
        raise HarnessError(f"{capture}: no AO reference (reference_ao.exr)")
    ref = cap.references["ao"]
    surface = ref >= 0
    errors = []
    for t in textures:
        ao = _ao_of(t)
        if ao.shape != ref.shape:
            raise HarnessError(f"{t}: {ao.shape[1]} x {ao.shape[0]}, the capture is {ref.shape[1]} x {ref.shape[0]}")
        errors.append(np.where(surface, ao - ref, 0.0))

    def panel(red, green, blue):  # each channel's share taken away from white
        return np.clip(1.0 - np.stack([red, green, blue], axis=-1), 0, 1)

    panels = [np.repeat(np.where(surface, ref, 1.0)[..., None], 3, axis=2)]
    for e in errors:
        d = np.clip(e / AO_ERROR_FULL, -1, 1)
        panels.append(panel(np.maximum(-d, 0), np.abs(d), np.maximum(d, 0)))
    for e in errors[1:]:
        g = np.clip((np.abs(errors[0]) - np.abs(e)) / AO_GAIN_FULL, -1, 1)
        panels.append(panel(np.maximum(g, 0), np.maximum(-g, 0), np.maximum(g, 0)))
    pad = np.ones((ref.shape[0], gap, 3), np.float32)
    write_image(Path(out), np.concatenate([x for a in panels for x in (a.astype(np.float32), pad)][:-1], axis=1))


if __name__ == "__main__":
    args = sys.argv[1:]
    columns = 3
    if args and args[0] == "--columns":
        if len(args) < 2 or not args[1].isdigit() or int(args[1]) < 1:
            found = args[1] if len(args) > 1 else "none"
            sys.exit(f"harness.preview: --columns needs a positive whole number, found {found}")
        columns, args = int(args[1]), args[2:]
    if len(args) == 3 and args[0] == "--capture":
        capture_thumbnail(Path(args[1]), Path(args[2]))
    elif len(args) >= 4 and args[0] == "--ao-errors":
        try:
            ao_error_row(Path(args[1]), [Path(p) for p in args[3:]], Path(args[2]))
        except HarnessError as e:
            sys.exit(f"harness.preview: {e}")
    elif len(args) >= 2:
        tile([Path(p) for p in args[1:]], Path(args[0]), columns=columns)
    else:
        sys.exit("usage: python -m harness.preview [--columns N] OUT.png IMAGE.png ...  |  --capture CAPTURE OUT.png"
                 "  |  --ao-errors CAPTURE OUT.png AO.exr ...")
