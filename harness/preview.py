"""Side-by-side previews: `python -m harness.preview OUT.png A.png B.png ...` tiles images (all the same
size) left to right, three to a row, for the README and the demo. `python -m harness.preview --capture
CAPTURE OUT.png` draws a capture's thumbnail for captures/README.md: its input colour, its AO reference and
its indirect-light reference (scaled so that its 99th percentile is white; black where no surface)."""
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
    elif len(args) >= 2:
        tile([Path(p) for p in args[1:]], Path(args[0]), columns=columns)
    else:
        sys.exit("usage: python -m harness.preview [--columns N] OUT.png IMAGE.png ...  |  --capture CAPTURE OUT.png")
