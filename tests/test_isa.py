"""`ssilvb isa`: pipelines compiled by AMD's compiler (ACO) on RADV's null device. The counts are
deterministic for one Mesa version; the SSILVB checks are ratios against the baselines compiled in the same
call, so a cost regression fails here the way an accuracy regression fails `regress`."""
from __future__ import annotations

from pathlib import Path

import pytest

from harness import isa
from harness.bench import configs
from harness.cli import main
from harness.errors import HarnessError
from harness.run import collect_definitions

DATA = Path(__file__).parent / "data"


def _job(name, effect, defines=None, w=320, h=180):
    return {"name": name, "effect": str(effect), "definitions": collect_definitions(w, h, None, {}, defines or {}),
            "technique": None, "width": w, "height": h}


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


# What the slice loop costs against its baselines on RDNA2 and GCN, Mesa 22.3.6. The bounds are the figures
# measured at the commit that made the loop leaner (sector coordinates from one segment area, one power law
# per step, integer mip sizes, no per-sample division in the connection test), with a little margin for
# another Mesa's scheduling; tighten them as the loop gets leaner. The targets are lower still
# (AO <= 1.4 x GTAO, default <= 1.3 x HBIL). Ratios alone would reward making GTAO slower, so the sample
# loop's own VALU count is bounded too.
RATIOS = {("ao-medium", "gtao-medium"): 1.95, ("medium", "hbil-medium"): 1.45}
SAMPLE_LOOP_VALU = {"navi21": {"ao-medium": 160, "medium": 212}, "vega10": {"ao-medium": 165, "medium": 219}}
# Waves per SIMD of the slice pass, as measured (GTAO / HBIL: navi21 24 / 10, vega10 6 / 3)
MIN_WAVES = {"navi21": {"ao-medium": 18, "medium": 10}, "vega10": {"ao-medium": 5, "medium": 2}}


@pytest.mark.parametrize("family", ["navi21", "vega10"])
def test_slice_loop_cost_against_the_baselines(family):
    names = sorted({n for pair in RATIOS for n in pair})
    jobs = [_job(c.name, c.effect, c.defines, 1920, 1080) for c in configs.resolve(names)]
    res = isa.measure(jobs, family)
    for (a, b), bound in RATIOS.items():
        q = isa.ratio(res, a, b, "Slices")
        assert q["valu_ratio"] <= bound, (family, a, b, q)
    for name, bound in SAMPLE_LOOP_VALU[family].items():
        loop = isa.sample_loop(isa.find_pass(res["configs"][name], "Slices"))
        assert loop["counts"]["valu"] <= bound, (family, name, loop["counts"])
    for name, bound in MIN_WAVES[family].items():
        assert isa.find_pass(res["configs"][name], "Slices")["waves_per_simd"] >= bound, (family, name)
    for name, passes in res["configs"].items():
        for p in passes:
            assert p["spilled_vgprs"] == 0 and p["spilled_sgprs"] == 0, (family, name, p["name"])


def test_isa_command(tmp_path, capsys):
    out = tmp_path / "isa.json"
    assert main(["isa", "--effect", str(DATA / "isa_loops.fx"), "--json", str(out), "--asm", str(tmp_path / "asm"),
                 "--size", "64x64"]) == 0
    text = capsys.readouterr().out
    assert "Null hardware (RADV NAVI21)" in text and "sample loop" in text
    assert out.is_file() and (tmp_path / "asm" / "navi21" / "isa_loops" / "Nested.s").read_text().count("BB") > 2
    assert main(["isa", "--configs", "ao-low", "--ratio", "ao-low/gtao-low"]) == 2
    assert "two of the configurations" in capsys.readouterr().err
