"""Side-by-side previews: `python -m harness.preview OUT.png A.png B.png ...` tiles images left to right
(all the same height), for the README and the demo."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from .errors import HarnessError
from .run import write_image


def tile(images: list[Path], out: Path, gap: int = 4) -> None:
    import OpenImageIO as oiio
    arrays = []
    for p in images:
        inp = oiio.ImageInput.open(str(p))
        if inp is None:
            raise HarnessError(f"{p}: cannot read ({oiio.geterror()})")
        a = np.asarray(inp.read_image(format="float"), np.float32)
        inp.close()
        arrays.append(a[..., :3] if a.shape[2] >= 3 else np.repeat(a[..., :1], 3, axis=2))
    h = arrays[0].shape[0]
    if any(a.shape[0] != h for a in arrays):
        raise HarnessError("images to tile must have the same height")
    pad = np.ones((h, gap, 3), np.float32)
    row = [x for a in arrays for x in (a, pad)][:-1]
    write_image(Path(out), np.concatenate(row, axis=1))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: python -m harness.preview OUT.png IMAGE.png ...")
    tile([Path(p) for p in sys.argv[2:]], Path(sys.argv[1]))
