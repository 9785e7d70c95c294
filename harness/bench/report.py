"""README's bench tables from a bench JSON: `python -m harness.bench.report BENCH.json [--group NAME=A,B ...]
[--ratio A/B ...] [--frame-plot OUT.png --configs A,B]`.

Per configuration: means over the captures in no group (the ones a design was measured on) of AO MAE,
indirect bias and final FLIP; FLIP / off (the configuration's final FLIP summed over the captures, over the
untouched frame's), with the worst capture's ratio and how many captures got closer to the truth, for those
captures and for each group; the slice pass's mean time. Per capture: final FLIP of off and each quality preset,
Medium / off, and AO MAE; a capture whose final FLIP (by more than 0.002) or AO MAE (by more than 0.001)
rises from one quality to the next is marked. `--ratio A/B`: the slice pass of A over B's, per capture (range).
`--frame-plot`: per capture, the light each configuration removed and the bounce it added, each over the truth's
(the records' frame_removed and frame_added), the captures in order of the first one's FLIP / off.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

QUALITIES = ("low", "medium", "high", "ultra")
TIE = 0.002  # final FLIP this close counts as equal when checking that error does not rise with quality
AO_TIE = 0.001  # the same for AO MAE


def _f(v, digits: int = 4) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


class Records:
    def __init__(self, records: list[dict]):
        self.by = {(r["capture"], r["config"]): r for r in records}
        self.captures = list(dict.fromkeys(r["capture"] for r in records))
        self.configs = list(dict.fromkeys(r["config"] for r in records))

    def e(self, cap: str, cfg: str, key: str):
        return self.by[(cap, cfg)]["error"][key]

    def mean(self, caps: list[str], cfg: str, key: str):
        v = [self.e(c, cfg, key) for c in caps if self.e(c, cfg, key) is not None]
        return statistics.mean(v) if v else None

    def ratio(self, cap: str, cfg: str) -> float:
        return self.e(cap, cfg, "final_flip") / self.e(cap, "off", "final_flip")

    def off_group(self, caps: list[str], cfg: str) -> str:
        """FLIP / off over `caps` (worst capture's ratio), captures closer to the truth than the untouched frame."""
        if not caps or self.e(caps[0], cfg, "final_flip") is None:
            return "-"
        total = sum(self.e(c, cfg, "final_flip") for c in caps) / sum(self.e(c, "off", "final_flip") for c in caps)
        below = sum(self.ratio(c, cfg) < 1 for c in caps)
        return f"{total:.3f} ({max(self.ratio(c, cfg) for c in caps):.3f}), {below}/{len(caps)}"

    def monotone(self, cap: str, key: str = "final_flip", tie: float = TIE) -> bool:
        """Whether `key` does not rise from Low to Ultra on `cap` (steps within `tie` count as equal)."""
        v = [self.e(cap, q, key) for q in QUALITIES]
        return all(a + tie >= b for a, b in zip(v, v[1:], strict=False))


def configurations(r: Records, groups: dict[str, list[str]]) -> str:
    tuned = [c for c in r.captures if not any(c in g for g in groups.values())]
    head = ["configuration", "AO MAE", "indirect bias", "final FLIP",
            "FLIP / off (worst capture), captures below off", *groups, "Slices ms"]
    rows = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for cfg in r.configs:
        slices = statistics.mean(r.by[(c, cfg)]["passes"].get("Slices", 0) for c in tuned)
        cells = [f"`{cfg}`", _f(r.mean(tuned, cfg, "ao_mae")), _f(r.mean(tuned, cfg, "gi_bias"), 2),
                 _f(r.mean(tuned, cfg, "final_flip")), r.off_group(tuned, cfg),
                 *(r.off_group([c for c in g if c in r.captures], cfg) for g in groups.values()), f"{slices:.0f}"]
        rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def captures(r: Records, groups: dict[str, list[str]]) -> str:
    rows = ["| capture | off | " + " | ".join(QUALITIES) + " | medium / off | AO MAE: medium, ao-medium, gtao-medium |",
            "|" + " --- |" * (len(QUALITIES) + 4)]
    held = {c for g in groups.values() for c in g}
    order = [c for c in r.captures if c not in held] + [c for c in r.captures if c in held]
    for c in order:
        flips = " | ".join(f"{r.e(c, q, 'final_flip'):.4f}" for q in QUALITIES)
        ao = ", ".join(f"{r.e(c, k, 'ao_mae'):.4f}" for k in ("medium", "ao-medium", "gtao-medium"))
        name = (f"`{c}`" + (" (held out)" if c in held else "")
                + ("" if r.monotone(c) else ", **FLIP rises with quality**")
                + ("" if r.monotone(c, "ao_mae", AO_TIE) else ", **AO rises with quality**"))
        rows.append(f"| {name} | {r.e(c, 'off', 'final_flip'):.4f} | {flips} | {r.ratio(c, 'medium'):.3f} | {ao} |")
    return "\n".join(rows)


def ratio_range(r: Records, a: str, b: str) -> str:
    v = [r.by[(c, a)]["passes"]["Slices"] / r.by[(c, b)]["passes"]["Slices"] for c in r.captures
         if (c, a) in r.by and (c, b) in r.by]
    return f"{a} / {b}, slice pass: {min(v):.2f}–{max(v):.2f}× over {len(v)} captures"


def frame_plot(r: Records, configs: list[str], path) -> None:
    """What the composite did against what the truth does, per capture: bars of frame_removed and frame_added
    for each configuration, the captures sorted by the first configuration's FLIP / off (named in red where the
    frame is further from the truth than the untouched one)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    missing = [c for c in configs + ["off"] if c not in r.configs]
    if missing:
        raise ValueError(f"no records of configuration(s) {', '.join(missing)}")
    def get(cap, cfg, key):  # records from before a key was added lack it; a capture may lack a configuration
        return r.by.get((cap, cfg), {"error": {}})["error"].get(key)
    caps = [c for c in r.captures if get(c, configs[0], "frame_removed") is not None
            and get(c, configs[0], "final_flip") is not None and get(c, "off", "final_flip")]
    if not caps:
        raise ValueError(f"no capture has frame_removed for {configs[0]} (records older than the key?)")
    caps.sort(key=lambda c: r.ratio(c, configs[0]))
    fig, ax = plt.subplots(figsize=(8, 0.32 * len(caps) + 1.6), dpi=110)
    h = 0.8 / (2 * len(configs))
    for k, cfg in enumerate(configs):
        for j, (key, colour) in enumerate((("frame_removed", "tab:blue"), ("frame_added", "tab:orange"))):
            y = [i - 0.4 + h * (2 * k + j + 0.5) for i in range(len(caps))]
            x = [get(c, cfg, key) or 0.0 for c in caps]
            ax.barh(y, x, h, color=colour, alpha=1.0 - 0.45 * k, hatch="//" if k else None,
                    label=f"{cfg}: {'light removed' if j == 0 else 'bounce added'}")
    ax.axvline(1.0, color="grey", lw=1)
    ax.set_yticks(range(len(caps)), [f"{c} ({r.ratio(c, configs[0]):.2f})" for c in caps], fontsize=7)
    for tick, c in zip(ax.get_yticklabels(), caps, strict=True):
        if r.ratio(c, configs[0]) > 1.0:
            tick.set_color("tab:red")
    ax.set_xlim(0, 1.6)
    ax.set_xlabel("of the truth's (1: all of it); capture (its FLIP / off)")
    ax.set_title("What the composite did to the frame, against what the truth does", fontsize=10)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.5 / (0.32 * len(caps) + 1.6)), ncol=2)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m harness.bench.report", description=__doc__.split("\n\n")[0])
    ap.add_argument("json", help="the records `ssilvb bench --json` wrote")
    ap.add_argument("--group", action="append", default=[], metavar="NAME=CAPTURE,...",
                    help="captures reported apart (held out), in their own column")
    ap.add_argument("--ratio", action="append", default=[], metavar="A/B", help="slice-pass time ratio")
    ap.add_argument("--frame-plot", metavar="OUT.png", help="plot the frame's split (light removed, bounce added)")
    ap.add_argument("--configs", default="medium", metavar="A,B", help="the configurations --frame-plot draws")
    a = ap.parse_args(argv)
    try:
        r = Records(json.loads(Path(a.json).read_text()))
        groups = {}
        for g in a.group:
            name, _, caps = g.partition("=")
            groups[name] = [c for c in caps.split(",") if c]
        if a.ratio:
            print("\n".join(ratio_range(r, *x.split("/", 1)) for x in a.ratio))
            return 0
        if a.frame_plot:
            from ..io import atomic_write
            atomic_write(a.frame_plot, lambda tmp: frame_plot(r, [c for c in a.configs.split(",") if c], tmp))
            print(f"wrote {a.frame_plot}")
            return 0
        print(configurations(r, groups) + "\n\n" + captures(r, groups))
        return 0
    except (OSError, ValueError, KeyError) as e:
        print(f"{a.json}: {e.__class__.__name__}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
