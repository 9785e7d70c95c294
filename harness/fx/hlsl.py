"""Turns a parsed effect into HLSL for glslang, and compiles one SPIR-V module per entry point.

Every module is checked by `spirv-val` and reflected with `spirv-cross --reflect`; the runtime builds its
descriptor layouts and packs its uniform blocks from that reflection, never from hand-kept offsets.
Modules are cached by a hash of the generated HLSL, the stage, the entry point and the tool versions, so a
second run of the same configuration invokes no compiler.
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from ..errors import FxError
from ..io import write_bytes
from .parse import Effect
from .preprocess import glslang_path

# Functions that stand in for ReShade intrinsics glslang lacks. parse.py rewrites `tex2Dfetch(s, ...)` to
# `__ssilvb_fetch(__tex_s, ...)` (and tex2Dsize likewise), `__tex_s` being the sampler's texture bound as a
# separate image. As in ReShade on D3D/Vulkan, a fetch outside the texture is the shader's responsibility.
PRELUDE = """\
float4 __ssilvb_fetch(Texture2D<float4> t, int2 c) { return t.Load(int3(c, 0)); }
float4 __ssilvb_fetch(Texture2D<float4> t, int4 c) { return t.Load(int3(c.xy, c.w)); }
float4 __ssilvb_fetch(Texture2D<float4> t, int2 c, int lod) { return t.Load(int3(c, lod)); }
int2 __ssilvb_size(Texture2D<float4> t, int lod) { uint w, h, n; t.GetDimensions(lod, w, h, n); return int2(w, h); }
int2 __ssilvb_size(Texture2D<float4> t) { return __ssilvb_size(t, 0); }
float3 __ssilvb_srgb_decode(float3 c)
{
    c = max(c, 0.0);
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}
float4 __ssilvb_srgb_decode(float4 c) { return float4(__ssilvb_srgb_decode(c.rgb), c.a); }
float3 __ssilvb_srgb_encode(float3 c)
{
    c = saturate(c);
    return c <= 0.0031308 ? c * 12.92 : 1.055 * pow(c, 1.0 / 2.4) - 0.055;
}
float4 __ssilvb_srgb_encode(float4 c) { return float4(__ssilvb_srgb_encode(c.rgb), c.a); }
int __ssilvb_address(int i, int n, int mode)
{
    if (mode == 1) return ((i % n) + n) % n;
    if (mode == 2) { int m = ((i % (2 * n)) + 2 * n) % (2 * n); return m < n ? m : 2 * n - 1 - m; }
    return clamp(i, 0, n - 1);
}
float __ssilvb_texel(Texture2D<float4> t, int2 c, int comp, int2 size, int mu, int mv)
{
    if ((mu == 3 && (c.x < 0 || c.x >= size.x)) || (mv == 3 && (c.y < 0 || c.y >= size.y))) return 0.0;
    return t.Load(int3(__ssilvb_address(c.x, size.x, mu), __ssilvb_address(c.y, size.y, mv), 0))[comp];
}
float4 __ssilvb_gather(Texture2D<float4> t, float2 uv, int comp, int2 offset, int mu, int mv)
{
    int2 size = __ssilvb_size(t, 0);
    int2 i = int2(floor(uv * float2(size) - 0.5)) + offset;
    return float4(__ssilvb_texel(t, i + int2(0, 1), comp, size, mu, mv),
                  __ssilvb_texel(t, i + int2(1, 1), comp, size, mu, mv),
                  __ssilvb_texel(t, i + int2(1, 0), comp, size, mu, mv),
                  __ssilvb_texel(t, i, comp, size, mu, mv));
}
"""

GLSLANG_FLAGS = ["-V", "-D", "--hlsl-dx9-compatible", "--target-env", "vulkan1.1"]
SPIRV_TARGET = "vulkan1.1"  # HLSL cbuffer packing needs relaxed block layout (Vulkan 1.1)


@dataclass
class Module:
    stage: str          # "vert" or "frag"
    entry: str
    spirv: bytes
    reflection: dict
    cached: bool


def emit(effect: Effect) -> str:
    """The HLSL glslang compiles: prelude, then the effect's code with `#line` directives so that every
    diagnostic names the original .fx or .fxh file and line."""
    out = ['#line 1 "<harness prelude>"', PRELUDE]
    prev = None
    for i, line in enumerate(effect.code.split("\n")):
        f, n = effect.pre.lines[i] if i < len(effect.pre.lines) else (effect.path, i + 1)
        if prev != (f, n - 1):
            out.append(f'#line {n} "{f}"')
        out.append(line)
        prev = (f, n)
    return "\n".join(out) + "\n"


def tool_versions() -> str:
    """Part of the cache key: a compiler upgrade must not reuse old modules."""
    global _VERSIONS
    if _VERSIONS is None:
        v = subprocess.run([glslang_path(), "--version"], capture_output=True, text=True).stdout
        _VERSIONS = " ".join(v.split())
    return _VERSIONS


_VERSIONS: str | None = None


def cache_dir() -> Path:
    base = os.environ.get("SSILVB_CACHE_DIR")
    if base:
        return Path(base)
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "ssilvb" / "spirv"


def _tool(name: str, package: str) -> str:
    exe = shutil.which(name)
    if not exe:
        raise FxError(f"{name} not found: install Debian's {package} (make deps does)")
    return exe


_ERR = re.compile(r"^(?:ERROR|WARNING): (.+?):(\d+): (.*)$")


def compile_entry(hlsl: str, stage: str, entry: str) -> Module:
    key = hashlib.sha256("\0".join([hlsl, stage, entry, " ".join(GLSLANG_FLAGS), tool_versions()])
                         .encode()).hexdigest()
    cdir = cache_dir()
    spv_path, refl_path = cdir / f"{key}.spv", cdir / f"{key}.json"
    if spv_path.is_file() and refl_path.is_file():
        try:
            data, side = spv_path.read_bytes(), json.loads(refl_path.read_text())
            # The sidecar holds the module's hash: a truncated or overwritten entry is rebuilt, not handed to the
            # driver (which reports only VK_ERROR_UNKNOWN)
            if isinstance(side, dict) and side.get("sha256") == hashlib.sha256(data).hexdigest():
                return Module(stage, entry, data, side["reflection"], True)
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache entry is rebuilt below
    with tempfile.TemporaryDirectory(prefix="ssilvb-cc-") as tmp:
        src, spv = Path(tmp) / "effect.hlsl", Path(tmp) / "out.spv"
        src.write_text(hlsl)
        proc = subprocess.run([glslang_path(), *GLSLANG_FLAGS, "-S", stage, "-e", entry, "-o", str(spv),
                               str(src)], capture_output=True, text=True, timeout=300)
        if proc.returncode != 0 or not spv.is_file():
            raise FxError(_compile_message(proc.stdout + proc.stderr, entry))
        val = subprocess.run([_tool("spirv-val", "spirv-tools"), "--target-env", SPIRV_TARGET, str(spv)],
                             capture_output=True, text=True, timeout=120)
        if val.returncode != 0:
            raise FxError(f"spirv-val rejects the module for {entry}: {(val.stdout + val.stderr).strip()}")
        refl = subprocess.run([_tool("spirv-cross", "spirv-cross"), str(spv), "--reflect"],
                              capture_output=True, text=True, timeout=120)
        if refl.returncode != 0:
            raise FxError(f"spirv-cross cannot reflect the module for {entry}: {refl.stderr.strip()}")
        data, reflection = spv.read_bytes(), json.loads(refl.stdout)
    write_bytes(spv_path, data)
    write_bytes(refl_path, json.dumps({"sha256": hashlib.sha256(data).hexdigest(), "reflection": reflection}).encode())
    return Module(stage, entry, data, reflection, False)


def _compile_message(out: str, entry: str) -> str:
    errors = []
    for line in out.splitlines():
        m = _ERR.match(line.strip())
        if m and line.strip().startswith("ERROR"):
            errors.append(f"{m.group(1)}:{m.group(2)}: {m.group(3).strip()}")
    if errors:
        return "\n".join(errors[:10])
    return f"glslang failed for entry point {entry}: {out.strip()[:800]}"


def compile_technique(effect: Effect, technique: str | None = None) -> dict[tuple[str, str], Module]:
    """All entry points the technique's passes use, compiled in parallel: {(stage, entry): Module}."""
    tech = effect.technique(technique)
    hlsl = emit(effect)
    wanted = []
    for p in tech.passes:
        keys = [("comp", p.compute_shader)] if p.compute_shader else [("vert", p.vertex_shader),
                                                                       ("frag", p.pixel_shader)]
        for key in keys:
            if key not in wanted:
                wanted.append(key)
    with ThreadPoolExecutor(max_workers=max(1, min(len(wanted), os.cpu_count() or 1))) as pool:
        mods = list(pool.map(lambda k: compile_entry(hlsl, *k), wanted))
    return dict(zip(wanted, mods, strict=True))
