"""A throughput model: `ssilvb isa` counts turned into modelled milliseconds on named AMD boards.

Per pass and pixel, the model takes the compiler's static counts (harness.isa) and the trip counts of its
loops (given by depth: for SSILVB's slice pass, slices, then 2 sides, then steps per side), and charges

    arithmetic: (VALU + 3 x transcendental) lane-cycles, at CUs x 64 lanes per clock (RDNA: 2 SIMD32 per CU;
                GCN: 4 SIMD16; transcendentals issue at a quarter of the rate on both)
    texture:    one clock of one texture unit per image instruction (a point-sampled 32-bit texel)

and the pass takes the longer of the two (perfect overlap). Board figures are the vendor's public
specifications (AMD product pages): compute units, boost clock, texture units.

What it leaves out, so what a measured time will differ by: every instruction of a loop body is charged on
every iteration, though a pixel skips the branches it does not take (an upper bound on arithmetic, unless a
wave's pixels diverge and take them all); scalar work, waits, branch overhead and export are not charged;
memory is charged as texture-unit issue only, with no cache misses and no bandwidth limit (a lower bound on
memory time); occupancy (waves per SIMD) is reported, not used, so latency that too few waves cannot hide is
not charged; clocks are boost clocks. Use it to compare configurations on one board, not as a prediction of
absolute frame time.
"""
from __future__ import annotations

from dataclasses import dataclass

from ..errors import HarnessError


@dataclass(frozen=True)
class Board:
    name: str
    family: str        # the RADV_FORCE_FAMILY whose compiler output it runs
    cus: int
    clock_mhz: float   # boost clock
    tmus: int


# AMD's published specifications (amd.com product pages): compute units, boost clock, texture units.
BOARDS = {
    "rx6800xt": Board("Radeon RX 6800 XT", "navi21", 72, 2250, 288),
    "rx6900xt": Board("Radeon RX 6900 XT", "navi21", 80, 2250, 320),
    "steamdeck": Board("Steam Deck APU", "vangogh", 8, 1600, 32),
    "rx7900xtx": Board("Radeon RX 7900 XTX", "gfx1100", 96, 2500, 384),
    "vega64": Board("Radeon RX Vega 64", "vega10", 64, 1546, 256),
    "rx580": Board("Radeon RX 580", "polaris10", 36, 1340, 144),
}
DEFAULT_BOARDS = ["rx6800xt", "steamdeck"]


def board(name: str) -> Board:
    if name not in BOARDS:
        raise HarnessError(f"unknown board {name!r} (boards: {', '.join(BOARDS)})")
    return BOARDS[name]


def dynamic_counts(p: dict, trips: dict[int, float]) -> tuple[float, float]:
    """(VALU-equivalent lane-cycles, image instructions) one pixel of pass `p` executes, with loops of depth
    d iterating trips[d] times (1 where not given)."""
    def weight(lp: dict) -> float:
        w = 1.0
        for depth in range(1, lp["depth"] + 1):
            w *= trips.get(depth, 1.0)
        return w

    def cost(c: dict) -> float:
        return c["valu"] + 3.0 * c["trans"]

    in_loops = {k: sum(lp["own"][k] for lp in p["loops"]) for k in ("valu", "trans", "vmem")}
    straight = {k: p["counts"][k] - in_loops[k] for k in in_loops}
    alu = cost(straight) + sum(weight(lp) * cost(lp["own"]) for lp in p["loops"])
    tex = straight["vmem"] + sum(weight(lp) * lp["own"]["vmem"] for lp in p["loops"])
    return alu, tex


def pass_ms(p: dict, b: Board, pixels: float, trips: dict[int, float] | None = None) -> dict:
    """Modelled milliseconds of one pass over `pixels` pixels: {"alu_ms", "tex_ms", "ms", "bound"}."""
    alu, tex = dynamic_counts(p, trips or {})
    clock = b.clock_mhz * 1e6
    alu_ms = pixels * alu / (b.cus * 64 * clock) * 1e3
    tex_ms = pixels * tex / (b.tmus * clock) * 1e3
    return {"alu_ms": alu_ms, "tex_ms": tex_ms, "ms": max(alu_ms, tex_ms),
            "bound": "arithmetic" if alu_ms >= tex_ms else "texture"}
