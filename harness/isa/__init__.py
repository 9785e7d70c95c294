"""`ssilvb isa`: what a real GPU compiler makes of each pass, without the GPU.

Every time the bench reports on this machine is a CPU-driver time, where arithmetic weighs differently from a
GPU. Mesa's RADV driver makes a "null" device for a named AMD chip when no AMD hardware is present
(RADV_FORCE_FAMILY); on it pipelines compile with ACO, AMD's production shader compiler in Mesa, and
VK_KHR_pipeline_executable_properties returns the compiler's statistics and the assembly
(../shared/notes/toolchain.md has the measurements). The counts are deterministic for one Mesa version.

One subprocess per family (the driver reads RADV_FORCE_FAMILY when the instance is made). Each builds the
technique's pipelines through harness.gpu.statistics, which uses the runner's own pipeline code, so what is
measured is what the harness runs. Loops are found in the assembly as backward branches; each loop body's
instructions are counted by class. A loop's count is static: every instruction in its body once, whichever
branches a pixel takes.
"""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
import tempfile
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import HarnessError

RADV_ICD = Path("/usr/share/vulkan/icd.d/radeon_icd.x86_64.json")
# RADV_FORCE_FAMILY names Mesa 22.3 accepts, and what they are (navi31 is not accepted; gfx1100 is RDNA3)
FAMILIES = {"navi21": "RDNA2, RX 6800 / 6900", "gfx1100": "RDNA3, RX 7900", "vangogh": "RDNA2 APU, Steam Deck",
            "vega10": "GCN5, RX Vega 56 / 64", "polaris10": "GCN4, RX 470 / 480 / 580"}
DEFAULT_FAMILIES = ["navi21"]

# Instruction classes. VALU counts every vector ALU instruction, transcendental ones included; "trans" counts
# those again (on RDNA they issue at a quarter of the rate).
_TRANS = re.compile(r"^v_(rcp|rsq|sqrt|exp|log|sin|cos)(_iflag)?_")
_VMEM = ("image_", "buffer_", "tbuffer_", "global_", "flat_", "scratch_")
_SMEM = ("s_load_", "s_buffer_load_", "s_scratch_", "s_dcache_")
CLASSES = ("valu", "trans", "salu", "vmem", "smem", "lds", "branch", "waitcnt", "export", "other")


def classify(mnemonic: str) -> tuple[str, ...]:
    """The classes one instruction counts in (transcendental ones in both valu and trans)."""
    m = mnemonic
    if m.startswith("v_"):
        return ("valu", "trans") if _TRANS.match(m) else ("valu",)
    if m.startswith(_VMEM):
        return ("vmem",)
    if m.startswith(_SMEM):
        return ("smem",)
    if m.startswith("ds_"):
        return ("lds",)
    if m.startswith("s_waitcnt"):
        return ("waitcnt",)
    if m.startswith(("s_branch", "s_cbranch")):
        return ("branch",)
    if m.startswith("exp"):
        return ("export",)
    if m in ("s_nop", "s_clause", "s_endpgm", "s_code_end") or m.startswith(("s_inst_prefetch", "s_sendmsg")):
        return ("other",)
    if m.startswith("s_"):
        return ("salu",)
    return ("other",)


@dataclass
class Loop:
    """One loop of a shader's assembly: its header block, its nesting depth (1 = outermost) and the classes
    of the instructions in its body, nested loops included (`counts`) and excluded (`own`: the work done once
    per iteration of this loop itself)."""
    header: str
    depth: int
    innermost: bool
    counts: dict
    own: dict
    first: int = 0  # instruction indices of the body, for nesting
    last: int = 0


@dataclass
class PassIsa:
    name: str
    pixel_shader: str
    sgprs: int
    vgprs: int
    spilled_sgprs: int
    spilled_vgprs: int
    code_bytes: int
    instructions: int
    waves_per_simd: int
    counts: dict                    # the whole pixel shader, by class
    loops: list = field(default_factory=list)
    exports: int = 0                # distinct colour targets the shader exports to
    targets: int = 0
    width: int = 0                  # of the pass's render targets
    height: int = 0


def _counts(mnemonics: list[str]) -> dict:
    out = dict.fromkeys(CLASSES, 0)
    for m in mnemonics:
        for c in classify(m):
            out[c] += 1
    return out


def parse_assembly(text: str) -> tuple[list[str], list[Loop], set[int]]:
    """ACO's listing: (mnemonics in order, loops, colour targets exported to). A loop is a branch back to a
    block at or before it; several back edges to one header are one loop."""
    mnemonics: list[str] = []
    labels: dict[str, int] = {}
    back: dict[str, int] = {}
    exports: set[int] = set()
    for line in text.splitlines():
        stripped = line.split(";", 1)[0].strip()
        if not stripped:
            continue
        if re.fullmatch(r"BB\d+:", stripped):
            labels[stripped[:-1]] = len(mnemonics)
            continue
        if not line.startswith(("\t", " ")):
            continue
        parts = stripped.replace(",", " ").split()
        m = parts[0]
        if m.startswith(("s_branch", "s_cbranch")) and len(parts) > 1 and parts[-1] in labels:
            back[parts[-1]] = len(mnemonics)  # a branch to a label already seen goes backwards
        if m == "exp" and len(parts) > 1 and parts[1].startswith("mrt") and parts[1][3:].isdigit():
            exports.add(int(parts[1][3:]))
        mnemonics.append(m)
    spans = sorted(((labels[h], end, h) for h, end in back.items()), key=lambda s: (s[0], -s[1]))
    loops = []
    for first, last, header in spans:
        depth = 1 + sum(1 for f, e, _ in spans if f <= first and last <= e and (f, e) != (first, last))
        nested = [(f, e) for f, e, _ in spans if first <= f and e <= last and (f, e) != (first, last)]
        own = [m for i, m in enumerate(mnemonics[first:last + 1], first) if not any(f <= i <= e for f, e in nested)]
        loops.append(Loop(header, depth, not nested, _counts(mnemonics[first:last + 1]), _counts(own), first, last))
    return mnemonics, loops, exports


def pass_isa(raw: dict) -> PassIsa:
    """One pass's figures from harness.gpu.statistics' record. Refuses a pass that exports to fewer colour
    targets than it renders to: the compiler dropped an output, and the counts would describe another
    shader."""
    s = raw["statistics"]
    asm = raw["representations"].get("Assembly", "")
    mnemonics, loops, exports = parse_assembly(asm)
    p = PassIsa(raw["pass"], raw["pixel_shader"], s.get("SGPRs", 0), s.get("VGPRs", 0), s.get("Spilled SGPRs", 0),
                s.get("Spilled VGPRs", 0), s.get("Code size", 0), s.get("Instructions", len(mnemonics)),
                s.get("Subgroups per SIMD", 0), _counts(mnemonics), loops, len(exports), raw["targets"],
                raw["width"], raw["height"])
    if asm and p.exports < p.targets:
        raise HarnessError(f"pass {p.name}: the compiled pixel shader exports to {p.exports} of its {p.targets} "
                           "render targets (the compiler dropped an output)")
    return p


# ---------------------------------------------------------------------------------------------------------------
# One process per family

def _environment(family: str, runtime_dir: str) -> dict:
    env = dict(os.environ)
    env.update({"VK_ICD_FILENAMES": str(RADV_ICD), "RADV_FORCE_FAMILY": family, "XDG_RUNTIME_DIR": runtime_dir,
                "MESA_SHADER_CACHE_DISABLE": "1"})
    env.pop("VK_DRIVER_FILES", None)  # newer loaders prefer it over VK_ICD_FILENAMES
    return env


def job(name: str, effect, definitions: dict, width: int, height: int, technique: str | None = None) -> dict:
    """One configuration for measure(): an effect, its preprocessor definitions and the frame size."""
    return {"name": name, "effect": str(effect), "definitions": definitions, "technique": technique,
            "width": width, "height": height}


def measure(jobs: list[dict], family: str, asm_dir: Path | None = None) -> dict:
    """Compile `jobs` ({"name", "effect", "definitions", "technique", "width", "height"}) on the RADV null
    device of `family`. Returns {"device", "driver", "family", "configs": {name: [PassIsa as dict]}}; with
    `asm_dir`, each pass's assembly goes to asm_dir/<family>/<name>/<pass>.s."""
    if family not in FAMILIES:
        raise HarnessError(f"unknown GPU family {family!r}; Mesa 22.3's RADV accepts {', '.join(FAMILIES)}")
    if not RADV_ICD.is_file():
        raise HarnessError(f"{RADV_ICD} not found: RADV is not installed (Debian: mesa-vulkan-drivers)")
    with tempfile.TemporaryDirectory(prefix="ssilvb-radv-") as runtime_dir:
        os.chmod(runtime_dir, 0o700)
        request = json.dumps({"jobs": jobs, "asm_dir": str(asm_dir / family) if asm_dir else None})
        proc = subprocess.run([sys.executable, "-m", "harness.isa"], input=request, capture_output=True, text=True,
                              env=_environment(family, runtime_dir), cwd=Path(__file__).resolve().parents[2])
    if proc.returncode != 0:
        tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
        raise HarnessError(f"isa on {family}: {tail}")
    out = json.loads(proc.stdout)
    out["family"] = family
    return out


def _worker() -> int:
    """The subprocess: read the request from stdin, compile on the only device the environment exposes, print
    the figures as JSON."""
    from ..errors import HarnessError as Error
    from ..gpu import Device
    from ..gpu.device import _version
    from ..gpu.statistics import pass_statistics
    from ..io import write_text
    from ..run import compile_effect
    request = json.loads(sys.stdin.read())
    try:
        configs = {}
        with Device("gpu", pipeline_statistics=True) as dev:
            if dev.can_execute:
                raise Error(f"expected RADV's null device, got {dev.name}")
            for job in request["jobs"]:
                c = compile_effect(job["effect"], job["width"], job["height"], job["definitions"], job["technique"])
                raws = pass_statistics(dev, c.effect, c.modules, job["width"], job["height"], job["technique"])
                configs[job["name"]] = [asdict(pass_isa(r)) for r in raws]
                if request["asm_dir"]:
                    for r in raws:
                        write_text(Path(request["asm_dir"]) / job["name"] / f"{r['pass']}.s",
                                   r["representations"].get("Assembly", ""))
            result = {"device": dev.name, "driver": f"Mesa {_version(dev.driver_version)}", "configs": configs}
    except Error as e:
        print(f"{e}", file=sys.stderr)
        return 2
    print(json.dumps(result))
    return 0


# ---------------------------------------------------------------------------------------------------------------
# Reading the figures

def sample_loop(p: dict) -> dict | None:
    """A pass's sample loop: the deepest innermost loop that reads a texture (for the slice pass, the march
    along one side of one slice)."""
    inner = [lp for lp in p["loops"] if lp["innermost"] and lp["counts"]["vmem"]]
    return max(inner, key=lambda lp: (lp["depth"], lp["counts"]["valu"]), default=None)


def find_pass(passes: list[dict], name: str) -> dict:
    for p in passes:
        if p["name"] == name:
            return p
    raise HarnessError(f"no pass named {name!r} (passes: {', '.join(p['name'] for p in passes)})")


def table(result: dict, only_pass: str | None = None) -> str:
    """Per configuration and pass: registers, spills, code size, instructions, waves per SIMD, the whole
    shader's instruction classes, then each loop's."""
    cols = ("valu", "trans", "salu", "vmem", "smem", "branch", "waitcnt")
    head = (f"{'pass':14} {'SGPR':>4} {'VGPR':>4} {'spill':>5} {'bytes':>6} {'instr':>5} {'waves':>5}  "
            + " ".join(f"{c:>7}" for c in cols))
    lines = [f"{result['device']}, {result['driver']} (ACO); waves: per SIMD as the driver reports them; counts are "
             "static (each instruction of a body once); a loop's row counts its own body, nested loops excluded"]
    for name, passes in result["configs"].items():
        lines += ["", f"{name}:", head]
        for p in passes:
            if only_pass and p["name"] != only_pass:
                continue
            spill = p["spilled_sgprs"] + p["spilled_vgprs"]
            lines.append(f"{p['name']:14} {p['sgprs']:4d} {p['vgprs']:4d} {spill:5d} {p['code_bytes']:6d} "
                         f"{p['instructions']:5d} {p['waves_per_simd']:5d}  "
                         + " ".join(f"{p['counts'][c]:7d}" for c in cols))
            sample = sample_loop(p)
            for lp in p["loops"]:
                tag = ("sample loop" if lp is sample else
                       f"loop {'  ' * (lp['depth'] - 1)}depth {lp['depth']}" + ("" if lp["innermost"] else ", own"))
                lines.append(f"  {tag:<{40}}  " + " ".join(f"{lp['own'][c]:7d}" for c in cols))
    return "\n".join(lines)


def ratio(result: dict, a: str, b: str, pass_name: str) -> dict:
    """Configuration a against b in one pass: sample-loop VALU (and transcendental) ratio, VGPRs and waves."""
    pa, pb = (find_pass(result["configs"][n], pass_name) for n in (a, b))
    la, lb = sample_loop(pa), sample_loop(pb)
    if la is None or lb is None:
        raise HarnessError(f"pass {pass_name}: no sample loop in {a if la is None else b}")
    return {"a": a, "b": b, "pass": pass_name, "valu": (la["counts"]["valu"], lb["counts"]["valu"]),
            "valu_ratio": la["counts"]["valu"] / lb["counts"]["valu"],
            "trans": (la["counts"]["trans"], lb["counts"]["trans"]),
            "vgprs": (pa["vgprs"], pb["vgprs"]), "waves": (pa["waves_per_simd"], pb["waves_per_simd"])}
