"""`ssilvb isa`: pipelines compiled by AMD's compiler (ACO) on RADV's null device. The counts are
deterministic for one Mesa version; the SSILVB checks are ratios against the baselines compiled in the same
call, so a cost regression fails here the way an accuracy regression fails `regress`."""
from __future__ import annotations

import functools
from pathlib import Path

import pytest

from harness import isa
from harness.bench import configs
from harness.cli import main
from harness.errors import HarnessError
from harness.run import collect_definitions

DATA = Path(__file__).parent / "data"


def _job(name, effect, defines=None, w=320, h=180):
    return isa.job(name, effect, collect_definitions(w, h, None, {}, defines or {}), w, h)


def test_the_loop_finder_reads_aco_listings():
    asm = "\n".join([
        "BB0:", "\ts_mov_b32 s0, 0", "\tv_mov_b32 v0, 0",
        "BB1:", "\tv_add_f32 v0, v0, v1", "\tv_sqrt_f32 v2, v0",
        "BB2:", "\timage_sample v3, v[0:1], s[0:7]", "\ts_waitcnt vmcnt(0)", "\ts_cbranch_scc1 BB2",
        "BB3:", "\ts_add_u32 s0, s0, 1", "\ts_cbranch_scc0 BB1",
        "BB4:", "\texp mrt0 v0, v0, v0, v0 done vm", "\texp mrt1 v1, v1, v1, v1", "\ts_endpgm"])
    mnemonics, loops, exports = isa.parse_assembly(asm)
    assert len(mnemonics) == 12 and exports == {0, 1}
    outer, inner = loops
    assert (outer.header, outer.depth, outer.innermost) == ("BB1", 1, False)
    assert (inner.header, inner.depth, inner.innermost) == ("BB2", 2, True)
    assert inner.counts["vmem"] == 1 and inner.counts["waitcnt"] == 1 and inner.counts["branch"] == 1
    assert outer.counts["valu"] == 2 and outer.counts["trans"] == 1 and outer.counts["vmem"] == 1
    assert outer.own["vmem"] == 0 and outer.own["valu"] == 2 and outer.own["salu"] == 1


def test_probe_loops_compile_to_the_loops_the_source_has():
    res = isa.measure([_job("loops", DATA / "isa_loops.fx")], "navi21")
    assert res["device"] == "Null hardware (RADV NAVI21)" and res["driver"].startswith("Mesa ")
    single, nested, straight = res["configs"]["loops"]
    assert [lp["depth"] for lp in single["loops"]] == [1]
    assert single["loops"][0]["counts"]["vmem"] == 1 and isa.sample_loop(single) is single["loops"][0]
    assert [lp["depth"] for lp in nested["loops"]] == [1, 2]
    outer, inner = nested["loops"]
    assert inner["counts"]["vmem"] == 1 and outer["own"]["vmem"] == 0 and outer["own"]["trans"] >= 1
    assert straight["loops"] == [] and straight["counts"]["vmem"] == 1
    for p in (single, nested, straight):
        assert p["exports"] == p["targets"] == 1 and p["vgprs"] > 0 and p["waves_per_simd"] > 0


def test_multiple_render_targets_all_export():
    """A pass writing two targets exports both (a structure freed early makes RADV drop an export)."""
    res = isa.measure([_job("generic", DATA / "generic.fx")], "vangogh")
    pair = isa.find_pass(res["configs"]["generic"], "Pair")
    assert pair["targets"] == 2 and pair["exports"] == 2


def test_an_unknown_family_is_refused():
    with pytest.raises(HarnessError, match="unknown GPU family 'navi99'.*navi21"):
        isa.measure([], "navi99")


# What the slice loop costs against its baselines on RDNA2 and GCN, Mesa 22.3.6. The counts are deterministic for
# one Mesa; the bounds are the figures measured at the commit that last changed the loop, with a VALU or two of
# margin (tighten them as the loop gets leaner). Measured: AO 148 / 108 = 1.37 x GTAO on navi21 (the target:
# 1.4), 157 / 111 = 1.41 on vega10 (GCN encodes no literal in a 3-operand instruction, and the sector cover's two
# constants cost a move each); the default 176 / 152 = 1.16 and 190 / 159 = 1.19 x HBIL (target 1.3). Both
# representations tell directions between the view vector and the projected normal from those beyond it: with it
# SSILVB's AO loop went 145 -> 150 VALU (11 -> 10 transcendental, the back face's coordinate needing no square root)
# and GTAO's 105 -> 111 (which reads dot(w, V) only for it); the radii squared once per pixel, not per sample, and
# the elevation clamped to [0, 1] (free) rather than [-1, 1], which made the horizons' own clamp redundant, then
# made them 148 and 108. Far samples lighting down to the edge (_SSILVB_FAR_HORIZON, a mask of lit sectors of its
# own) made the default 176 -> 185 on navi21 (1.22 x HBIL) and 190 -> 198 on vega10 (1.25), AO alone unchanged;
# adding each sample's light to the pixel's sum, weighted by its slice, in place of a per-slice sum (3 registers
# fewer through the march) made them 186 / 153 and 201 / 160; the mip levels' floor(log2) read from the step
# distance's exponent (a transcendental fewer per sample, a VALU more), 187 / 154 and 202 / 161, AO 149 / 109 and
# 158 / 112; the steps' power law with the division by the step count taken into the span once per pixel (a
# register and an instruction fewer per sample), 184 / 151 and 197 / 158, AO 148 / 108 and 157 / 111; each sample's
# thickness read with its depth (_SSILVB_THICKNESS_MODEL 2), in place of max(Thickness, 0.1 z), 182 / 151 and
# 195 / 158, AO 146 / 108 = 1.35 and 155 / 111 = 1.40; the sector mask's empty range taken by the full mask's select
# and no guard before the back face's rsqrt (both bit-identical), 180 / 151 = 1.19 and 193 / 158 = 1.22, AO 144 / 108
# = 1.33 and 153 / 111 = 1.38; h's sign on its square-root factor (an fma with h(0)) and the back face's O as a
# quadratic in x^2, 178 / 151 = 1.18 and 191 / 158 = 1.21, AO 142 / 108 = 1.31 and 151 / 111 = 1.36; the full-mask
# test once per side, not per sample, and, without light, the back face's O linear in x^2 and the sector count at
# most 31, 177 / 151 = 1.17 and 190 / 158 = 1.20, AO 138 / 108 = 1.28 and 147 / 111 = 1.32; the march's sample and
# the bitmask's faces in the order that frees registers (a scheduling change for ACO, bit-identical), 177 / 151 and
# 191 / 157 = 1.22 (HBIL lost one too), AO 138 / 108 and 147 / 111; with the planes beyond the screen's edge the
# default (every representation takes them: the edge sample's coordinates are kept through the march for light),
# 179 / 153 = 1.17 and 195 / 162 = 1.20, AO 139 / 109 and 148 / 112; with the plane's line cut at the tangent plane
# rather than skipped below it, 181 / 153 = 1.18 and 197 / 162 = 1.22; with wide surfaces' nearer samples joined at
# 1.5 times the slope (_SSILVB_CONTINUITY_WIDE: the thickness's sign, a compare with the previous depth, a select;
# GCN moves the 1.5, which is no inline constant there), 185 / 153 = 1.21 and 202 / 162 = 1.25, AO 143 / 109 = 1.31
# and 153 / 112 = 1.37.
# Ratios alone would reward making the baselines slower, so the sample loop's own VALU count is bounded too.
RATIOS = {"navi21": {("ao-medium", "gtao-medium"): 1.32, ("medium", "hbil-medium"): 1.21},
          "vega10": {("ao-medium", "gtao-medium"): 1.37, ("medium", "hbil-medium"): 1.25}}
SAMPLE_LOOP_VALU = {"navi21": {"ao-medium": 143, "medium": 185}, "vega10": {"ao-medium": 153, "medium": 202}}
# The slice loop's own body (per slice, outside the march) at default features, every ambient source compiled in
# (the source is a uniform): measured 292 on navi21, 297 on vega10 (289 and 292 before the steps' scale was taken
# per pixel, which saves 3 VALU per sample and costs these 3 and 5 per slice; 279 and 277 before the normal and V
# were made again per slice to free the march's registers, 293 and 297 before the light was summed per sample),
# where the directional ambient's per-slice bisection made it 891 and its lookups from the direction alone 459;
# 273 and 271 since the ambient's two ways both end at the function's end (272 on vega10 with the planes beyond the
# screen's edge, their line cut at the tangent plane).
SLICE_BODY_VALU = {"navi21": {"medium": 273}, "vega10": {"medium": 272}}
# Waves per SIMD of the slice pass, as measured: not below today's, and at least the baseline's in the same call (the
# issue's target). Today navi21 AO 40 VGPRs and 24 waves (GTAO 40, 24), the default 64 and 16 (HBIL 72, 14); vega10
# AO 36 and 7 (GTAO 36, 7), the default 68 and 3 (HBIL 72, 3). (On vega10 AO alone was a wave behind GTAO, 40 VGPRs
# against 36, until the march's sample and the bitmask's faces were made in the order that frees registers and the
# slice's weight was made after the march; on navi21 the default 80 and 12 until the ambient's early returns went,
# and 88 and 10 with the mask of lit sectors until the light was summed per sample.) With the planes beyond the
# screen's edge as the default, in every representation: navi21 AO 40 and 24 (GTAO 48, 20), the default 72 and 14
# (HBIL 72, 14); vega10 AO 40 and 6 (GTAO 40, 6), the default 68 and 3 (HBIL 76, 3).
MIN_WAVES = {"navi21": {"ao-medium": 24, "medium": 14}, "vega10": {"ao-medium": 6, "medium": 3}}
WAVES_OF_BASELINE = {"navi21": [("ao-medium", "gtao-medium"), ("medium", "hbil-medium")],
                     "vega10": [("ao-medium", "gtao-medium"), ("medium", "hbil-medium")]}


SLICE_CONFIGS = ["ao-medium", "gtao-medium", "medium", "hbil-medium"]


@functools.cache
def _slice_configs(family):
    """The slice loop's configurations and their baselines, compiled at 1080p once per family for the tests
    below."""
    from harness.bench.modelled import config_jobs
    cfgs = configs.resolve(SLICE_CONFIGS)
    return cfgs, isa.measure(config_jobs(cfgs, 1920, 1080), family)


@pytest.mark.parametrize("family", ["navi21", "vega10"])
def test_slice_loop_cost_against_the_baselines(family):
    res = _slice_configs(family)[1]
    for (a, b), bound in RATIOS[family].items():
        q = isa.ratio(res, a, b, "Slices")
        assert q["valu_ratio"] <= bound, (family, a, b, q)
    for name, bound in SAMPLE_LOOP_VALU[family].items():
        loop = isa.sample_loop(isa.find_pass(res["configs"][name], "Slices"))
        assert loop["counts"]["valu"] <= bound, (family, name, loop["counts"])
    for name, bound in SLICE_BODY_VALU[family].items():
        body = [lp for lp in isa.find_pass(res["configs"][name], "Slices")["loops"] if lp["depth"] == 1]
        assert body and body[0]["own"]["valu"] <= bound, (family, name, body[0]["own"] if body else None)
    waves = {name: isa.find_pass(res["configs"][name], "Slices")["waves_per_simd"] for name in res["configs"]}
    for name, bound in MIN_WAVES[family].items():
        assert waves[name] >= bound, (family, name, waves)
    for name, baseline in WAVES_OF_BASELINE[family]:
        assert waves[name] >= waves[baseline], (family, name, waves)
    for name, passes in res["configs"].items():
        for p in passes:
            assert p["spilled_vgprs"] == 0 and p["spilled_sgprs"] == 0, (family, name, p["name"])


# The target for the throughput model: SSILVB's AO slice pass at 1080p at most 1.25 x GTAO's on the two
# boards it names. Measured at the commit that met it: 0.8966 / 0.7184 ms on an RX 6800 XT (navi21's counts) and
# 11.35 / 9.092 ms on the Steam Deck (vangogh's), both 1.248 (`ssilvb isa --configs ao-medium gtao-medium --model
# rx6800xt steamdeck`); 0.8778 / 0.7184 and 11.11 / 9.092 (1.222) since the full-mask test went per side, the back
# face's O linear and the sector count at most 31 without light; 0.8818 / 0.7202 and 11.16 / 9.115 (1.224) since
# the slice's weight is made after the march without light (navi21: 4 VALU more per slice, GTAO 1).
MODELLED_RATIO = {"rx6800xt": 1.25, "steamdeck": 1.25}


@pytest.mark.parametrize("board", sorted(MODELLED_RATIO))
def test_modelled_ao_slice_pass_against_gtao(board):
    from harness.bench.modelled import modelled_ms
    from harness.isa import model
    b = model.board(board)
    cfgs, res = _slice_configs(b.family)
    by_name = {c.name: c for c in cfgs}
    ao, gtao = (modelled_ms(res["configs"][n], by_name[n], None, {}, b)["slices_ms"]
                for n in ("ao-medium", "gtao-medium"))
    assert ao / gtao <= MODELLED_RATIO[board], (board, ao, gtao)


def test_isa_command(tmp_path, capsys):
    out = tmp_path / "isa.json"
    assert main(["isa", "--effect", str(DATA / "isa_loops.fx"), "--json", str(out), "--asm", str(tmp_path / "asm"),
                 "--size", "64x64"]) == 0
    text = capsys.readouterr().out
    assert "Null hardware (RADV NAVI21)" in text and "sample loop" in text
    assert out.is_file() and (tmp_path / "asm" / "navi21" / "isa_loops" / "Nested.s").read_text().count("BB") > 2
    assert main(["isa", "--configs", "ao-low", "--ratio", "ao-low/gtao-low"]) == 2
    assert "two of the configurations" in capsys.readouterr().err
    assert main(["isa", "--configs", "ao-low", "-D", "SSILVB_DEPTH_MIPS=1"]) == 2  # refused, not silently dropped
    assert "-D and --preset apply to --effect only" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------------------------
# The throughput model

def _loop(depth, innermost, own, counts=None):
    full = dict.fromkeys(isa.CLASSES, 0)
    return {"depth": depth, "innermost": innermost, "own": {**full, **own}, "counts": {**full, **(counts or own)}}


def test_the_model_multiplies_loop_bodies_by_their_trips():
    from harness.isa import model
    outer = _loop(1, False, {"valu": 10, "trans": 1}, {"valu": 30, "trans": 1, "vmem": 2})
    inner = _loop(2, True, {"valu": 20, "vmem": 2})
    p = {"counts": {**dict.fromkeys(isa.CLASSES, 0), "valu": 35, "trans": 2, "vmem": 3}, "loops": [outer, inner]}
    alu, tex = model.dynamic_counts(p, {1: 4, 2: 5})
    # Straight line: 35 - 30 VALU of which 2 - 1 transcendental (3 more cycles each), 3 - 2 fetches; the outer
    # loop's own body 4 times, the inner one 4 x 5 times.
    assert alu == (5 + 3 * 1) + 4 * (10 + 3 * 1) + 20 * 20 and tex == 1 + 20 * 2
    b = model.Board("test", "navi21", cus=2, clock_mhz=1000, tmus=8)
    t = model.pass_ms(p, b, pixels=1e6, trips={1: 4, 2: 5})
    assert t["alu_ms"] == pytest.approx(1e6 * alu / (2 * 64 * 1e9) * 1e3)
    assert t["tex_ms"] == pytest.approx(1e6 * tex / (8 * 1e9) * 1e3)
    assert t["ms"] == max(t["alu_ms"], t["tex_ms"]) and t["bound"] == "texture"  # 41 fetches on 8 units
    with pytest.raises(HarnessError, match="unknown board 'gtx480'.*rx6800xt"):
        model.board("gtx480")


def test_slice_trips_come_from_the_effects_quality_table():
    from harness.bench.modelled import quality_table, slice_trips
    table = {c.name: c for c in configs.resolve(["medium", "ao-medium", "gtao-medium", "hbil-medium", "dense",
                                                  "medium-indirect-ao-radius", "low"])}
    q = quality_table(table["medium"])
    assert len(q) == 4 and all(len(t) == 3 for t in q)
    slices, steps, far = q[1]
    assert slice_trips(table["medium"], None, {})[0] == {1: slices, 2: 2, 3: steps + far}
    assert slice_trips(table["hbil-medium"], None, {})[0][3] == steps + far  # HBIL lights too: far steps
    for name in ("ao-medium", "gtao-medium", "medium-indirect-ao-radius"):  # no indirect light beyond the radius
        assert slice_trips(table[name], None, {})[0][3] == steps, name
    assert slice_trips(table["dense"], None, {})[0] == {1: 16, 2: 2, 3: 48}
    # Skipped sky pixels do not march; samples lost to full masks and the screen's edge are not taken
    trips, marching = slice_trips(table["medium"], None, {"sky_pixels": 0.5, "fullmask_samples": 0.1,
                                                           "offscreen_samples": 0.1})
    assert marching == 0.5 and trips[3] == pytest.approx((steps + far) * (1 - 0.2 / 0.5))


def test_the_bench_and_tune_take_the_model(tmp_path):
    from harness.bench import run_bench, summary
    from harness.bench.modelled import add_modelled
    from harness.bench.tune import tune
    from harness.capture import load_capture
    cap = load_capture(Path(__file__).parent.parent / "captures" / "open-sky")
    cfgs = configs.resolve(["low", "low-half"])
    records = run_bench([cap], cfgs, repeat=1, progress=lambda s: None)
    add_modelled(records, cfgs, [cap], ["rx6800xt", "steamdeck"])
    full, half = records
    for r in records:
        assert r["modelled"]["steamdeck"]["ms"] > r["modelled"]["rx6800xt"]["ms"] > 0
    assert half["modelled"]["rx6800xt"]["slices_ms"] < 0.5 * full["modelled"]["rx6800xt"]["slices_ms"]
    assert "rx6800xt total ms (model)" in summary(records)
    lines = []
    budget = (full["modelled"]["rx6800xt"]["ms"] + half["modelled"]["rx6800xt"]["ms"]) / 2
    chosen, _ = tune([cap], budget, tmp_path / "Deck.ini", ["low", "low-half"], repeat=1, progress=lines.append,
                     budget_model="rx6800xt")
    assert chosen.name == "low-half" and any("modelled on rx6800xt" in line for line in lines)
