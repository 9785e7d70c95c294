"""`make gpu-bench`: the bench's key configurations timed on a GPU, in a few minutes, for README.

    python -m harness.bench.gpu [--out docs/bench] [--repeat N] [--model BOARD]

Four bench-size captures (a room, open sky, thin geometry, a held-out scene) and the configurations the README
compares: the quality presets' ends, AO only against GTAO, the default against HBIL, half resolution and the
fetch-only twins. Refuses to run without a GPU (CPU-driver times are the bench's own). Writes
gpu-<device>.json and .md into --out and prints the slice-pass ratios, each with the device named; with
--model, the modelled figures of that board sit beside the measured ones, for checking the model."""
from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from ..capture import load_capture
from ..errors import HarnessError
from ..gpu import Device
from ..io import write_text
from ..run import REPO
from . import markdown, run_bench
from .configs import resolve
from .report import Records, ratio_range

CAPTURES = ["demo-room", "open-sky", "fence", "holdout-market"]
# medium-mips-1: every sample at its own texel, fewer instructions and scattered addresses (slower on the CPU driver
# at 960 x 540; README, "Depth for far samples"): which side wins on a GPU's texture cache.
# ao-medium-thickness-growing: without the DepthThickness pass and its 64-bit depth reads (README, "Thickness from
# the surface's extent"): what they cost on a GPU
CONFIGS = ["low", "medium", "ultra", "medium-half", "medium-mips-1", "ao-medium", "ao-medium-thickness-growing",
           "gtao-medium", "hbil-medium", "medium-fetchonly", "ao-medium-fetchonly"]
RATIOS = [("ao-medium", "gtao-medium"), ("medium", "hbil-medium"), ("medium-half", "medium"),
          ("medium-mips-1", "medium"), ("ao-medium", "ao-medium-thickness-growing"), ("medium", "medium-fetchonly"),
          ("ao-medium", "ao-medium-fetchonly")]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m harness.bench.gpu", description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=str(REPO / "docs" / "bench"))
    ap.add_argument("--repeat", type=int, default=10)
    ap.add_argument("--model", metavar="BOARD", help="add this board's modelled figures (harness.isa.model)")
    a = ap.parse_args(argv)
    try:
        with Device("gpu") as dev:
            name = dev.name
        caps = [load_capture(REPO / "captures" / "bench" / c) for c in CAPTURES]
        configs = resolve(CONFIGS)
        print(f"gpu-bench: {len(caps)} captures x {len(configs)} configurations on {name}, {a.repeat} runs each",
              file=sys.stderr)
        records = run_bench(caps, configs, a.repeat, "gpu", progress=lambda m: print(m, file=sys.stderr))
        if a.model:
            from .modelled import add_modelled
            add_modelled(records, configs, caps, [a.model])
    except HarnessError as e:
        print(f"gpu-bench: {e}", file=sys.stderr)
        return 2
    slug = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
    out = Path(a.out)
    write_text(out / f"gpu-{slug}.json", json.dumps(records, indent=1) + "\n")
    r = Records(records)
    lines = [f"Slice pass ratios on {name} (commit {records[0]['commit']}), per capture:"]
    lines += [f"- {ratio_range(r, x, y)}" for x, y in RATIOS]
    write_text(out / f"gpu-{slug}.md", markdown(records) + "\n" + "\n".join(lines) + "\n")
    print("\n".join(lines))
    print(f"gpu-bench: wrote {out / f'gpu-{slug}.json'} and .md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
