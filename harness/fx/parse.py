"""Parses the declarations of a preprocessed ReShade FX effect.

The FX language is HLSL plus five kinds of top-level declaration that no HLSL compiler accepts: `texture`,
`sampler`, annotated `uniform`s with defaults, `technique` and `pass`. This module finds them, records them as
an `Effect` (the harness's only description of the pipeline, read from the .fx every time), and hands the rest
of the text, with those declarations removed, to `hlsl.py`. The supported subset is documented in
harness/fx/README.md; anything outside it is an `FxError` naming the construct and its file and line.
Nothing here evaluates code: values are parsed by a small arithmetic evaluator over literal tokens.
"""
from __future__ import annotations

import bisect
import dataclasses
import re
from dataclasses import dataclass, field

from ..errors import FxError
from .preprocess import BACKSLASH_MARK, QUOTE_MARK, Preprocessed

# --------------------------------------------------------------------------------------------------------------
# Tokens

_TOKEN = re.compile(r"""
  (?P<ws>\s+)
| (?P<comment>//[^\n]*|/\*.*?\*/)
| (?P<str>"(?:[^"\\\n]|\\.)*")
| (?P<num>0[xX][0-9a-fA-F]+[uUlL]*|(?:\d+\.\d*|\.\d+|\d+)(?:[eE][+-]?\d+)?[fFhHuUlL]*)
| (?P<id>[A-Za-z_][A-Za-z0-9_]*)
| (?P<op>::|<<=|>>=|<<|>>|<=|>=|==|!=|&&|\|\||\+\+|--|[-+*/%&|^]=|[{}()\[\];,.<>=+\-*/%&|^!~?:\#@])
| (?P<bad>.)
""", re.S | re.X)


@dataclass
class Tok:
    kind: str
    text: str
    start: int
    end: int
    line: int  # 0-based index into Preprocessed.lines


def tokenize(pre: Preprocessed) -> list[Tok]:
    text = pre.text
    newlines = [i for i, c in enumerate(text) if c == "\n"]
    toks: list[Tok] = []
    for m in _TOKEN.finditer(text):
        kind = m.lastgroup
        if kind in ("ws", "comment"):
            continue
        line = bisect.bisect_right(newlines, m.start() - 1) if newlines else 0
        if kind == "bad":
            raise FxError(f"unexpected character {m.group(0)!r}", pre.where(line))
        toks.append(Tok(kind, m.group(0), m.start(), m.end(), line))
    return toks


# --------------------------------------------------------------------------------------------------------------
# The effect model

TEXTURE_FORMATS = ("R8", "R16", "R16F", "R32F", "R32I", "R32U", "RG8", "RG16", "RG16F", "RG32F",
                   "RGBA8", "RGBA16", "RGBA16F", "RGBA32F", "RGB10A2")
ADDRESS_MODES = ("CLAMP", "WRAP", "REPEAT", "MIRROR", "BORDER")
FILTERS = ("POINT", "LINEAR", "ANISOTROPIC")
BLEND_FACTORS = ("ZERO", "ONE", "SRCCOLOR", "INVSRCCOLOR", "SRCALPHA", "INVSRCALPHA", "DESTALPHA",
                 "INVDESTALPHA", "DESTCOLOR", "INVDESTCOLOR", "SRC_COLOR", "INV_SRC_COLOR", "SRC_ALPHA",
                 "INV_SRC_ALPHA", "DEST_ALPHA", "INV_DEST_ALPHA", "DEST_COLOR", "INV_DEST_COLOR")
BLEND_OPS = ("ADD", "SUBTRACT", "REVSUBTRACT", "REV_SUBTRACT", "MIN", "MAX")


@dataclass
class Texture:
    name: str
    where: str
    semantic: str | None = None  # "COLOR", "DEPTH" or None (a render target of the effect)
    width: int = 0
    height: int = 0
    format: str = "RGBA8"
    mip_levels: int = 1
    annotations: dict = field(default_factory=dict)


@dataclass
class Sampler:
    name: str
    where: str
    texture: str = ""
    address_u: str = "CLAMP"
    address_v: str = "CLAMP"
    address_w: str = "CLAMP"
    mag_filter: str = "LINEAR"
    min_filter: str = "LINEAR"
    mip_filter: str = "LINEAR"
    srgb: bool = False
    min_lod: float = 0.0
    max_lod: float = 1000.0
    lod_bias: float = 0.0
    binding: int = 0  # combined image sampler; the separate image used by tex2Dfetch/tex2Dsize is binding + 1


@dataclass
class Uniform:
    name: str
    where: str
    base: str        # bool, int, uint, float
    rows: int = 1    # vector size (or matrix rows)
    cols: int = 1    # matrix columns (1 for vectors)
    annotations: dict = field(default_factory=dict)
    default: list = field(default_factory=list)  # flattened, len == rows * cols; zeros when not given

    @property
    def type_name(self) -> str:
        if self.cols > 1:
            return f"{self.base}{self.rows}x{self.cols}"
        return self.base if self.rows == 1 else f"{self.base}{self.rows}"

    @property
    def size(self) -> int:
        return self.rows * self.cols

    @property
    def source(self) -> str | None:
        """ReShade's runtime-fed uniforms (`source = "framecount"` and so on)."""
        return self.annotations.get("source")


@dataclass
class Pass:
    name: str
    where: str
    vertex_shader: str = ""
    pixel_shader: str = ""
    render_targets: list = field(default_factory=list)  # texture names; empty means the back buffer
    clear: bool = False
    blend: bool = False
    src_blend: str = "ONE"
    dest_blend: str = "ZERO"
    blend_op: str = "ADD"
    src_blend_alpha: str = "ONE"
    dest_blend_alpha: str = "ZERO"
    blend_op_alpha: str = "ADD"
    write_mask: int = 0xF
    srgb_write: bool = False
    generate_mips: bool = True
    vertex_count: int = 3
    stencil: dict = field(default_factory=dict)  # StencilEnable and its states, when enabled
    compute_shader: str = ""          # a compute pass (ReShade 5+): its entry point, threads per group
    threads: tuple = (1, 1, 1)
    dispatch: tuple = (1, 1, 1)       # DispatchSizeX/Y/Z: thread groups


@dataclass
class Storage:
    """`storage2D NAME { Texture = T; MipLevel = n; };`: a texture's mip level, written by compute passes."""
    name: str
    where: str
    texture: str = ""
    mip: int = 0
    binding: int = 0


@dataclass
class Technique:
    name: str
    where: str
    annotations: dict = field(default_factory=dict)
    passes: list = field(default_factory=list)


@dataclass
class Effect:
    """Everything the .fx declares, plus its code with the declarations taken out."""
    path: str
    pre: Preprocessed
    code: str                      # HLSL body: same line count as pre.text
    textures: dict = field(default_factory=dict)
    samplers: dict = field(default_factory=dict)
    uniforms: dict = field(default_factory=dict)
    techniques: list = field(default_factory=list)
    storages: dict = field(default_factory=dict)

    def technique(self, name: str | None = None) -> Technique:
        if not self.techniques:
            raise FxError("the effect declares no technique", self.path)
        if name is None:
            return self.techniques[0]
        if name == "all" and not any(t.name == "all" for t in self.techniques):
            # Every technique in declaration order, as ReShade's list runs them when all are enabled: the back
            # buffer one leaves is the next one's COLOR. Pass names are prefixed with their technique's.
            passes = [dataclasses.replace(p, name=f"{t.name}.{p.name}") for t in self.techniques for p in t.passes]
            return Technique("all", self.techniques[0].where, {}, passes)
        for t in self.techniques:
            if t.name == name:
                return t
        raise FxError(f"no technique named {name!r} (declared: {', '.join(t.name for t in self.techniques)})",
                      self.path)

    def outputs(self) -> dict[str, tuple[str, list[int]]]:
        """The results the effect declares on its textures with `output = "name:channels ..."` (channels from
        rgba, e.g. "indirect:rgb ao:a"): name -> (texture, channel indices)."""
        out = {}
        for tex in self.textures.values():
            for name, channels in _output_items(tex.annotations.get("output"), tex.where):
                out[name] = (tex.name, ["rgba".index(c) for c in channels])
        return out

    def views(self) -> dict[str, tuple[str, int]]:
        """The views the effect declares on a uniform with `output = "name:value ..."` (a debug view's number, or
        a strength at 0): name -> (uniform, the value that shows it)."""
        out = {}
        for u in self.uniforms.values():
            for name, value in _output_items(u.annotations.get("output"), u.where, values=True):
                out[name] = (u.name, int(value))
        return out


def _output_items(text, where: str, values: bool = False) -> list[tuple[str, str]]:
    if text is None:
        return []
    if not isinstance(text, str):
        raise FxError("the output annotation must be a string", where)
    items = []
    for item in text.split():
        name, _, rest = item.partition(":")
        ok = name.isidentifier() and (rest.isdigit() if values else
                                      rest and all(c in "rgba" for c in rest) and len(set(rest)) == len(rest))
        if not ok:
            raise FxError(f"output annotation item {item!r} is not name:{'value' if values else 'channels'}", where)
        items.append((name, rest))
    return items


# --------------------------------------------------------------------------------------------------------------
# Parser

_TOP_KEYWORDS = {"texture", "texture1D", "texture2D", "texture3D", "sampler", "sampler1D", "sampler2D",
                 "sampler3D", "storage", "storage1D", "storage2D", "storage3D", "uniform", "technique"}
_UNSUPPORTED_INTRINSICS = {
    "tex2Dlodoffset": "offset fetches", "tex2Doffset": "offset fetches", "atomicAdd": "atomics",
    "atomicMin": "atomics", "atomicMax": "atomics", "atomicAnd": "atomics", "atomicOr": "atomics",
    "atomicXor": "atomics", "atomicExchange": "atomics", "atomicCompareExchange": "atomics",
}
# ReShade intrinsics that need the texture object itself: rewritten to prelude functions on the sampler's
# separate image (see hlsl.PRELUDE).
_IMAGE_INTRINSICS = {"tex2Dfetch": "__ssilvb_fetch", "tex2Dsize": "__ssilvb_size", "tex2Dgather": "__ssilvb_gather",
                     "tex2DgatherR": "__ssilvb_gather", "tex2DgatherG": "__ssilvb_gather",
                     "tex2DgatherB": "__ssilvb_gather", "tex2DgatherA": "__ssilvb_gather"}
# A gather's four texels, in D3D's order, fetched with the sampler's address mode (the prelude's numbering)
_GATHER_ADDRESS = {"CLAMP": 0, "WRAP": 1, "MIRROR": 2, "BORDER": 3}
_TYPE = re.compile(r"^(bool|int|uint|float)([1-4])?(?:x([1-4]))?$")
# Stencil states (ReShade's names and their aliases) -> (key, kind); the comparison functions and operations
# map to Vulkan's enumerations' names
_STENCIL_STATES = {"StencilEnable": ("enable", "bool"), "StencilReadMask": ("read_mask", "int"),
                   "StencilWriteMask": ("write_mask", "int"), "StencilRef": ("ref", "int"),
                   "StencilReference": ("ref", "int"), "StencilFunc": ("func", "func"),
                   "StencilPass": ("pass", "op"), "StencilPassOp": ("pass", "op"), "StencilFail": ("fail", "op"),
                   "StencilFailOp": ("fail", "op"), "StencilZFail": ("depth_fail", "op"),
                   "StencilDepthFail": ("depth_fail", "op"), "StencilDepthFailOp": ("depth_fail", "op")}
STENCIL_FUNCS = {"NEVER": "NEVER", "LESS": "LESS", "EQUAL": "EQUAL", "LEQUAL": "LESS_OR_EQUAL",
                 "LESSEQUAL": "LESS_OR_EQUAL", "GREATER": "GREATER", "NOTEQUAL": "NOT_EQUAL",
                 "GEQUAL": "GREATER_OR_EQUAL", "GREATEREQUAL": "GREATER_OR_EQUAL", "ALWAYS": "ALWAYS"}
STENCIL_OPS = {"KEEP": "KEEP", "ZERO": "ZERO", "REPLACE": "REPLACE", "INCRSAT": "INCREMENT_AND_CLAMP",
               "INCR": "INCREMENT_AND_WRAP", "DECRSAT": "DECREMENT_AND_CLAMP", "DECR": "DECREMENT_AND_WRAP",
               "INVERT": "INVERT"}
STORAGE_BINDING_BASE = 512  # storage images' bindings, after every sampler's (1 + 2k, 2 + 2k)
# A storage object's image format in SPIR-V (glslang's vk::image_format names) and element type
_STORAGE_FORMAT = {"R8": "r8", "R16": "r16", "R16F": "r16f", "R32F": "r32f", "R32I": "r32i", "R32U": "r32ui",
                   "RG8": "rg8", "RG16": "rg16", "RG16F": "rg16f", "RG32F": "rg32f", "RGBA8": "rgba8",
                   "RGBA16": "rgba16", "RGBA16F": "rgba16f", "RGBA32F": "rgba32f", "RGB10A2": "rgb10_a2"}
# ReShade's compute intrinsics that are HLSL's under another name
_COMPUTE_RENAMES = {"barrier": "GroupMemoryBarrierWithGroupSync", "memoryBarrier": "AllMemoryBarrier",
                    "groupMemoryBarrier": "GroupMemoryBarrier"}


class _Parser:
    def __init__(self, pre: Preprocessed, toks: list[Tok], path: str):
        self.pre, self.toks, self.path, self.i = pre, toks, path, 0
        self.constants: dict = {}  # file-scope `static const` values, for declarations that use them
        self.effect_textures: dict = {}  # texture name -> semantic, for rewrites that need it

    # cursor helpers
    def peek(self, k: int = 0) -> Tok | None:
        j = self.i + k
        return self.toks[j] if j < len(self.toks) else None

    def where(self, tok: Tok | None = None) -> str:
        tok = tok or self.peek() or (self.toks[-1] if self.toks else None)
        return self.pre.where(tok.line) if tok else self.path

    def next(self, what: str = "a token") -> Tok:
        t = self.peek()
        if t is None:
            raise FxError(f"unexpected end of file, expected {what}", self.where())
        self.i += 1
        return t

    def expect(self, text: str) -> Tok:
        t = self.next(repr(text))
        if t.text != text:
            raise FxError(f"expected {text!r}, found {t.text!r}", self.where(t))
        return t

    def ident(self, what: str) -> Tok:
        t = self.next(what)
        if t.kind != "id":
            raise FxError(f"expected {what}, found {t.text!r}", self.where(t))
        return t

    def accept(self, text: str) -> bool:
        t = self.peek()
        if t is not None and t.text == text:
            self.i += 1
            return True
        return False

    # values -------------------------------------------------------------------------------------------------
    def value(self, stop: set[str]):
        """Parse a value up to (not including) a token in `stop`: number, string, bool, identifier (enum),
        arithmetic on numbers, `floatN(...)` constructors and `{ ... }` lists. Returns a scalar or a list."""
        v = self._sum(stop)
        t = self.peek()
        if t is not None and t.text not in stop:
            raise FxError(f"unexpected {t.text!r} in value", self.where(t))
        return v

    def _sum(self, stop):
        v = self._product(stop)
        while (t := self.peek()) is not None and t.text in ("+", "-") and t.text not in stop:
            self.i += 1
            r = self._product(stop)
            v = _arith(t.text, v, r, self.where(t))
        return v

    def _product(self, stop):
        v = self._unary(stop)
        while (t := self.peek()) is not None and t.text in ("*", "/", "%") and t.text not in stop:
            self.i += 1
            r = self._unary(stop)
            v = _arith(t.text, v, r, self.where(t))
        return v

    def _unary(self, stop):
        t = self.next("a value")
        if t.text == "-":
            return _arith("*", -1, self._unary(stop), self.where(t))
        if t.text == "+":
            return self._unary(stop)
        if t.text == "(":
            v = self._sum({")"})
            self.expect(")")
            return v
        if t.text == "{":
            return self._list("}")
        if t.kind == "num":
            return _number(t.text, self.where(t))
        if t.kind == "str":
            s = _unescape(t.text[1:-1])
            while (n := self.peek()) is not None and n.kind == "str":  # adjacent literals concatenate
                self.i += 1
                s += _unescape(n.text[1:-1])
            return s
        if t.kind == "id":
            if t.text in ("true", "false"):
                return t.text == "true"
            if t.text in self.constants:  # a `static const` declared earlier at file scope
                return self.constants[t.text]
            if _TYPE.match(t.text) and self.peek() is not None and self.peek().text == "(":
                self.i += 1
                return self._list(")")
            return _Enum(t.text)
        raise FxError(f"unexpected {t.text!r} in value", self.where(t))

    def _list(self, close: str) -> list:
        items: list = []
        while not self.accept(close):
            v = self._sum({",", close})
            items.extend(v if isinstance(v, list) else [v])
            if not self.accept(","):
                self.expect(close)
                break
        return items

    def annotations(self) -> dict:
        ann: dict = {}
        if not self.accept("<"):
            return ann
        while not self.accept(">"):
            if self.peek() is not None and self.peek(1) is not None and self.peek(1).kind == "id":
                self.i += 1  # old form: `string ui_type = "..."`; the type word carries nothing
            key = self.ident("an annotation name")
            self.expect("=")
            ann[key.text] = _plain(self.value({";"}))
            self.expect(";")
        return ann

    def states(self, what: str) -> list[tuple[Tok, object]]:
        """`{ Key = value; ... }` as a list of (key token, value)."""
        self.expect("{")
        out = []
        while not self.accept("}"):
            key = self.ident(f"a {what} property")
            self.expect("=")
            if key.text == "ComputeShader":  # CS<8, 8> or CS<8, 8, 1>: the entry point and its threads per group
                entry = self.ident("a compute shader")
                threads = [1, 1, 1]
                if self.accept("<"):
                    threads = [int(_num_or_fail(v, "threads per group", self.where(entry)))
                               for v in self._list(">")] + [1, 1]
                out.append((key, (entry.text, tuple(threads[:3]))))
            else:
                out.append((key, self.value({";"})))
            self.expect(";")
        return out

    # declarations -------------------------------------------------------------------------------------------
    def texture(self, kw: Tok) -> Texture:
        if kw.text in ("texture1D", "texture3D"):
            raise FxError(f"'{kw.text}' is outside the supported subset (2D textures only)", self.where(kw))
        name = self.ident("a texture name")
        tex = Texture(name.text, self.where(name))
        if self.accept(":"):
            sem = self.ident("a semantic").text.upper()
            if sem not in ("COLOR", "DEPTH"):
                raise FxError(f"texture semantic {sem!r} is outside the supported subset (COLOR, DEPTH)",
                              self.where(name))
            tex.semantic = sem
        tex.annotations = self.annotations()
        props = self.states("texture") if self.peek() is not None and self.peek().text == "{" else []
        self.expect(";")
        for key, v in props:
            k = key.text
            if k in ("Width", "Height", "MipLevels"):
                if isinstance(v, float) and v >= 1:
                    v = int(v)  # BUFFER_WIDTH * 0.5: ReShade converts the constant to an integer, truncating
                if not isinstance(v, int) or isinstance(v, bool) or v < 1:
                    raise FxError(f"texture {k} must be a positive integer, got {v!r}", self.where(key))
                setattr(tex, {"Width": "width", "Height": "height", "MipLevels": "mip_levels"}[k], v)
            elif k == "Format":
                f = str(v)
                if f not in TEXTURE_FORMATS:
                    raise FxError(f"texture format {f!r} is not one of {', '.join(TEXTURE_FORMATS)}",
                                  self.where(key))
                tex.format = f
            else:
                raise FxError(f"texture property {k!r} is outside the supported subset", self.where(key))
        if tex.semantic is None and (tex.width == 0 or tex.height == 0):
            raise FxError(f"texture {tex.name} needs Width and Height", tex.where)
        return tex

    def sampler(self, kw: Tok) -> Sampler:
        if kw.text in ("sampler1D", "sampler3D"):
            raise FxError(f"'{kw.text}' is outside the supported subset (2D samplers only)", self.where(kw))
        if self.peek() is not None and self.peek().text == "<":
            raise FxError("typed samplers (sampler2D<T>) are outside the supported subset", self.where(kw))
        name = self.ident("a sampler name")
        s = Sampler(name.text, self.where(name))
        self.annotations()
        for key, v in self.states("sampler"):
            k = key.text
            if k == "Texture":
                s.texture = str(v)
            elif k in ("AddressU", "AddressV", "AddressW"):
                mode = str(v).upper()
                if mode not in ADDRESS_MODES:
                    raise FxError(f"{k} must be one of {', '.join(ADDRESS_MODES)}, got {v!r}", self.where(key))
                setattr(s, "address_" + k[-1].lower(), "WRAP" if mode == "REPEAT" else mode)
            elif k in ("MagFilter", "MinFilter", "MipFilter"):
                f = str(v).upper()
                if f not in FILTERS:
                    raise FxError(f"{k} must be one of {', '.join(FILTERS)}, got {v!r}", self.where(key))
                setattr(s, {"MagFilter": "mag_filter", "MinFilter": "min_filter", "MipFilter": "mip_filter"}[k],
                        "LINEAR" if f == "ANISOTROPIC" else f)
            elif k == "SRGBTexture":
                s.srgb = bool(v)
            elif k in ("MinLOD", "MaxLOD", "MipLODBias"):
                setattr(s, {"MinLOD": "min_lod", "MaxLOD": "max_lod", "MipLODBias": "lod_bias"}[k],
                        float(_num_or_fail(v, k, self.where(key))))
            else:
                raise FxError(f"sampler property {k!r} is outside the supported subset", self.where(key))
        self.expect(";")
        if not s.texture:
            raise FxError(f"sampler {s.name} names no Texture", s.where)
        return s

    def storage(self, kw: Tok) -> Storage:
        if kw.text in ("storage1D", "storage3D"):
            raise FxError(f"'{kw.text}' is outside the supported subset (2D storage only)", self.where(kw))
        name = self.ident("a storage name")
        st = Storage(name.text, self.where(name))
        self.annotations()
        for key, v in self.states("storage"):
            if key.text == "Texture":
                st.texture = str(v)
            elif key.text == "MipLevel":
                st.mip = int(_num_or_fail(v, "MipLevel", self.where(key)))
            else:
                raise FxError(f"storage property {key.text!r} is outside the supported subset", self.where(key))
        self.expect(";")
        if not st.texture:
            raise FxError(f"storage {st.name} names no Texture", st.where)
        return st

    def uniform(self, kw: Tok) -> tuple[Uniform, str]:
        t = self.ident("a uniform type")
        m = _TYPE.match(t.text)
        if not m:
            raise FxError(f"uniform type {t.text!r} is outside the supported subset "
                          "(bool, int, uint, float and their vectors and matrices)", self.where(t))
        name = self.ident("a uniform name")
        if self.peek() is not None and self.peek().text == "[":
            raise FxError("uniform arrays are outside the supported subset", self.where(name))
        if self.accept(":"):
            self.ident("a semantic")
        u = Uniform(name.text, self.where(name), m.group(1), int(m.group(2) or 1), int(m.group(3) or 1))
        u.annotations = self.annotations()
        default: list = []
        if self.accept("="):
            v = self.value({";"})
            default = v if isinstance(v, list) else [v]
            if len(default) == 1 and u.size > 1:
                default = default * u.size
            if len(default) != u.size:
                raise FxError(f"uniform {u.name} ({u.type_name}) has a default of {len(default)} values",
                              u.where)
            for d in default:
                if isinstance(d, (_Enum, str)):
                    raise FxError(f"uniform {u.name} default is not a number: {d}", u.where)
        self.expect(";")
        u.default = [_coerce(u.base, d) for d in default] if default else [_coerce(u.base, 0)] * u.size
        return u, f"uniform {u.type_name} {u.name};"

    def technique(self, kw: Tok) -> Technique:
        name = self.ident("a technique name")
        tech = Technique(name.text, self.where(name))
        tech.annotations = self.annotations()
        self.expect("{")
        while not self.accept("}"):
            p = self.ident("'pass'")
            if p.text != "pass":
                raise FxError(f"expected 'pass', found {p.text!r}", self.where(p))
            pname = f"pass{len(tech.passes)}"
            if self.peek() is not None and self.peek().kind == "id":
                pname = self.next().text
            ps = Pass(pname, self.where(p))
            self.annotations()
            for key, v in self.states("pass"):
                self._pass_state(ps, key, v)
            if ps.compute_shader and (ps.vertex_shader or ps.pixel_shader or ps.render_targets):
                raise FxError(f"pass {pname} is a compute pass: it takes no VertexShader, PixelShader or "
                              "RenderTarget", ps.where)
            if not ps.compute_shader and (not ps.vertex_shader or not ps.pixel_shader):
                raise FxError(f"pass {pname} needs VertexShader and PixelShader (or ComputeShader)", ps.where)
            tech.passes.append(ps)
        return tech

    def _pass_state(self, ps: Pass, key: Tok, v) -> None:
        k, where = key.text, self.where(key)
        if k == "VertexShader":
            ps.vertex_shader = str(v)
        elif k == "PixelShader":
            ps.pixel_shader = str(v)
        elif re.fullmatch(r"RenderTarget[0-7]?", k):
            idx = int(k[-1]) if k[-1].isdigit() else 0
            while len(ps.render_targets) <= idx:
                ps.render_targets.append(None)
            ps.render_targets[idx] = str(v)
        elif k == "ClearRenderTargets":
            ps.clear = bool(v)
        elif k in ("BlendEnable", "BlendEnable0"):
            ps.blend = bool(v)
        elif k in ("SrcBlend", "DestBlend", "SrcBlendAlpha", "DestBlendAlpha", "SrcBlend0", "DestBlend0"):
            f = str(v).upper()
            if f not in BLEND_FACTORS:
                raise FxError(f"{k} must be one of {', '.join(BLEND_FACTORS)}, got {v!r}", where)
            attr = {"SrcBlend": "src_blend", "DestBlend": "dest_blend", "SrcBlendAlpha": "src_blend_alpha",
                    "DestBlendAlpha": "dest_blend_alpha"}[k.rstrip("0")]
            setattr(ps, attr, f.replace("_", ""))
        elif k in ("BlendOp", "BlendOpAlpha", "BlendOp0"):
            op = str(v).upper()
            if op not in BLEND_OPS:
                raise FxError(f"{k} must be one of {', '.join(BLEND_OPS)}, got {v!r}", where)
            setattr(ps, "blend_op_alpha" if k == "BlendOpAlpha" else "blend_op", op.replace("_", ""))
        elif k in ("RenderTargetWriteMask", "ColorWriteMask", "RenderTargetWriteMask0", "ColorWriteMask0"):
            ps.write_mask = int(_num_or_fail(v, k, where)) & 0xF
        elif k == "SRGBWriteEnable":
            ps.srgb_write = bool(v)
        elif k == "GenerateMipMaps":
            ps.generate_mips = bool(v)
        elif k == "VertexCount":
            ps.vertex_count = int(_num_or_fail(v, k, where))
        elif k == "PrimitiveTopology":
            if str(v).upper() != "TRIANGLELIST":
                raise FxError(f"PrimitiveTopology {v!r} is outside the supported subset (TRIANGLELIST)", where)
        elif k in _STENCIL_STATES:
            key, kind = _STENCIL_STATES[k]
            if kind == "bool":
                ps.stencil[key] = bool(v)
            elif kind == "int":
                ps.stencil[key] = int(_num_or_fail(v, k, where)) & 0xFF
            else:
                name = str(v).upper()
                table = STENCIL_FUNCS if kind == "func" else STENCIL_OPS
                if name not in table:
                    raise FxError(f"{k} must be one of {', '.join(table)}, got {v!r}", where)
                ps.stencil[key] = table[name]
        elif k == "ComputeShader":
            ps.compute_shader, ps.threads = v
            if any(t < 1 for t in ps.threads) or ps.threads[0] * ps.threads[1] * ps.threads[2] > 1024:
                raise FxError(f"threads per group {ps.threads}: each at least 1, at most 1024 in all", where)
        elif k in ("DispatchSizeX", "DispatchSizeY", "DispatchSizeZ"):
            n = _num_or_fail(v, k, where)
            if isinstance(n, float):
                n = int(n)  # BUFFER_WIDTH / 8.0: converted to an integer, as for texture sizes
            if n < 1:
                raise FxError(f"{k} must be at least 1, got {v!r}", where)
            d = list(ps.dispatch)
            d["XYZ".index(k[-1])] = n
            ps.dispatch = tuple(d)
        else:
            raise FxError(f"pass state {k!r} is outside the supported subset", where)


_CLOSER = {"(": ")", "[": "]", "{": "}"}


def check_brackets(pre: Preprocessed, toks: list[Tok]) -> None:
    """Every (, [ and { closed by its own partner, in order. A header with an unclosed bracket otherwise
    swallows the effect that includes it, and the error would be reported far from it ("no technique")."""
    stack: list[Tok] = []
    for t in toks:
        if t.kind != "op":
            continue
        if t.text in _CLOSER:
            stack.append(t)
        elif t.text in (")", "]", "}"):
            if not stack:
                raise FxError(f"{t.text!r} closes nothing", pre.where(t.line))
            opener = stack.pop()
            if _CLOSER[opener.text] != t.text:
                raise FxError(f"{opener.text!r} at {pre.where(opener.line)} is closed by {t.text!r}",
                              pre.where(t.line))
    if stack:
        raise FxError(f"{stack[-1].text!r} is never closed", pre.where(stack[-1].line))


def parse(pre: Preprocessed, path: str) -> Effect:
    """Split a preprocessed effect into its declarations and its HLSL code (namespaces flattened first)."""
    from .namespaces import flatten
    pre = flatten(pre)
    toks = tokenize(pre)
    check_brackets(pre, toks)
    p = _Parser(pre, toks, path)
    eff = Effect(path, pre, "")
    edits: list[tuple[int, int, str]] = []  # (start, end, replacement) over pre.text
    depth, prev = 0, None
    while p.peek() is not None:
        t = p.peek()
        at_statement = depth == 0 and (prev is None or prev.text in (";", "}"))
        if at_statement and t.kind == "id" and t.text in _TOP_KEYWORDS:
            start_tok = t
            p.i += 1
            kw = t.text
            replacement = ""
            if kw.startswith("texture"):
                d = p.texture(t)
                _unique(eff, d.name, d.where)
                eff.textures[d.name] = d
            elif kw.startswith("sampler"):
                d = p.sampler(t)
                _unique(eff, d.name, d.where)
                d.binding = 1 + 2 * len(eff.samplers)
                eff.samplers[d.name] = d
                replacement = (f"[[vk::binding({d.binding}, 0)]] sampler2D {d.name}; "
                               f"[[vk::binding({d.binding + 1}, 0)]] Texture2D<float4> __tex_{d.name};")
            elif kw.startswith("storage"):
                d = p.storage(t)
                _unique(eff, d.name, d.where)
                d.binding = STORAGE_BINDING_BASE + len(eff.storages)
                eff.storages[d.name] = d
                replacement = f"\0storage:{d.name}"  # declared with its texture's format below
            elif kw == "uniform":
                d, replacement = p.uniform(t)
                _unique(eff, d.name, d.where)
                eff.uniforms[d.name] = d
            else:
                eff.techniques.append(p.technique(t))
            end_tok = p.toks[p.i - 1]
            edits.append((start_tok.start, end_tok.end, replacement))
            prev = end_tok if end_tok.text in (";", "}") else Tok("op", ";", 0, 0, 0)
            continue
        if at_statement and t.text == "static":
            _record_constant(p)
        p.i += 1
        if t.text in ("{", "("):
            depth += 1
        elif t.text in ("}", ")"):
            depth = max(0, depth - 1)
        elif t.kind == "id" and t.text in _UNSUPPORTED_INTRINSICS:
            raise FxError(f"'{t.text}' ({_UNSUPPORTED_INTRINSICS[t.text]}) is outside the supported subset",
                          p.where(t))
        elif t.kind == "id" and t.text in _SAMPLING and _decodes_in_shader(p, eff):
            _wrap_call(p, t, "__ssilvb_srgb_decode(", edits)
            if t.text in _IMAGE_INTRINSICS:
                _rewrite_image_intrinsic(p, t, eff, edits)
        elif t.kind == "id" and t.text in _IMAGE_INTRINSICS:
            _rewrite_image_intrinsic(p, t, eff, edits)
        elif t.kind == "id" and t.text == "tex2Dstore":
            _rewrite_store(p, t, eff, edits)
        elif t.kind == "id" and t.text in _COMPUTE_RENAMES and p.peek() is not None and p.peek().text == "(":
            edits.append((t.start, t.end, _COMPUTE_RENAMES[t.text]))
        prev = t
    _check_references(eff)
    _check_unreachable(p)
    _declare_storages(eff, edits)
    _numthreads(p, eff, edits)
    eff.code = _apply(pre.text, edits) + _srgb_write_entries(p, eff)
    _check_entry_points(eff)
    return eff


def _record_constant(p: _Parser) -> None:
    """`static const TYPE NAME = value;` at file scope: its value, when it is a constant the evaluator can
    read, for texture sizes and states that name it (ReShade allows `Width = SIZE`). The tokens stay in the
    HLSL."""
    at = p.i
    try:
        if p.peek(1) is None or p.peek(1).text != "const" or p.peek(2) is None or not _TYPE.match(p.peek(2).text):
            return
        name = p.peek(3)
        if name is None or name.kind != "id" or p.peek(4) is None or p.peek(4).text != "=":
            return
        p.i += 5
        value = p.value({";"})
        if not isinstance(value, (_Enum, str)):
            p.constants[name.text] = value
    except FxError:
        pass  # not a literal constant (a function call...): HLSL's business, not the declarations'
    finally:
        p.i = at


def _check_entry_points(eff: Effect) -> None:
    """Every pass's shaders are functions of the effect (glslang would otherwise compile an empty module)."""
    for tech in eff.techniques:
        for ps in tech.passes:
            for role, name in (("VertexShader", ps.vertex_shader), ("PixelShader", ps.pixel_shader),
                               ("ComputeShader", ps.compute_shader)):
                if name and not re.search(rf"\b{re.escape(name)}\s*\(", eff.code):
                    raise FxError(f"pass {ps.name}: {role} = {name}, but the effect has no function {name}",
                                  ps.where)


_JUMPS = {"return", "break", "continue", "discard"}


def _check_unreachable(p: _Parser) -> None:
    """ReShade's compiler rejects any statement after a `return`, `break`, `continue` or `discard` in the same
    block ("unreachable code"); glslang accepts it, so without this check an effect that compiles here fails in
    every ReShade. A jump is a statement of its block when it follows `{`, `;`, `}` or a `case` label's `:`; the
    next token after its `;` must then close the block or start another `case`."""
    toks = p.toks
    for i, t in enumerate(toks):
        if t.kind != "id" or t.text not in _JUMPS or i == 0 or toks[i - 1].text not in ("{", ";", "}", ":"):
            continue
        depth, j = 0, i + 1
        while j < len(toks) and not (depth == 0 and toks[j].text == ";"):
            if toks[j].text in ("(", "[", "{"):
                depth += 1
            elif toks[j].text in (")", "]", "}"):
                depth -= 1
            j += 1
        nxt = toks[j + 1] if j + 1 < len(toks) else None
        if nxt is not None and nxt.text not in ("}", "case", "default"):
            raise FxError(f"unreachable code after '{t.text}' (ReShade's compiler rejects statements after "
                          "return, break, continue or discard in the same block)", p.where(nxt))


def _rewrite_image_intrinsic(p: _Parser, t: Tok, eff: Effect, edits: list) -> None:
    """`tex2Dfetch(s, ...)` -> `__ssilvb_fetch(__tex_s, ...)`: glslang's DX9 samplers carry no image, so the
    harness binds each sampler's texture a second time as a separate image (see parse.Sampler.binding)."""
    lp, arg = p.peek(), p.peek(1)
    if lp is None or lp.text != "(" or arg is None:
        return
    if t.text == "tex2Dfetch" and arg.kind == "id" and arg.text in eff.storages:
        # tex2Dfetch(st, c) -> st[uint2(c)]: small edits around the arguments, which keep their own rewrites
        args, close = _call_args(p)
        if len(args) != 2:
            raise FxError("tex2Dfetch(storage, coords) takes two arguments", p.where(t))
        edits.append((t.start, p.toks[args[1][0]].start, f"{arg.text}[uint2("))
        edits.append((p.toks[close].start, p.toks[close].end, ")]"))
        return
    if arg.kind != "id" or arg.text not in eff.samplers:
        raise FxError(f"{t.text} on {arg.text!r}: the harness supports {t.text} only on samplers declared at "
                      "file scope (not on sampler parameters)", p.where(t))
    if t.text.startswith("tex2Dgather"):
        p.effect_textures = {n: x.semantic for n, x in eff.textures.items()}
        _rewrite_gather(p, t, eff.samplers[arg.text], edits)
        return
    edits.append((t.start, t.end, _IMAGE_INTRINSICS[t.text]))
    edits.append((arg.start, arg.end, "__tex_" + arg.text))


_SAMPLING = {"tex2D", "tex2Dlod", "tex2Dgrad", "tex2Dbias", "tex2Dproj", "tex2Dfetch"}


def _sdr(eff: Effect) -> bool:
    """An SDR back buffer (BUFFER_COLOR_SPACE 1, sRGB-encoded values): in ReShade an 8-bit one, whose sRGB view
    SRGBTexture and SRGBWriteEnable use; an HDR one has none, and ReShade ignores both flags there."""
    return str(eff.pre.definitions.get("BUFFER_COLOR_SPACE", "1")) in ("0", "1")


def _decodes_in_shader(p: _Parser, eff: Effect) -> bool:
    """Whether the sampling call at p.i - 1 reads the back buffer through an SRGBTexture sampler: the harness's
    back buffer is float (captures are), so the sRGB decode ReShade's 8-bit sRGB view does is written into the
    shader. Exact at texel centres; between texels it filters encoded values where ReShade filters decoded
    ones. (An 8-bit texture gets a real sRGB view in the runtime.)"""
    arg = p.peek(1)
    if p.peek() is None or p.peek().text != "(" or arg is None or arg.text not in eff.samplers:
        return False
    s = eff.samplers[arg.text]
    tex = eff.textures.get(s.texture)
    return s.srgb and tex is not None and tex.semantic == "COLOR" and _sdr(eff)


def _wrap_call(p: _Parser, t: Tok, prefix: str, edits: list) -> None:
    """prefix + the call at t + ")" (small edits: the call's own rewrites stay)."""
    _, close = _call_args(p)
    edits.append((t.start, t.start, prefix))
    edits.append((p.toks[close].end, p.toks[close].end, ")"))


def _srgb_write_entries(p: _Parser, eff: Effect) -> str:
    """Passes with SRGBWriteEnable that write the back buffer of an SDR frame: ReShade's 8-bit sRGB view encodes
    what the pixel shader returns; the harness's float back buffer cannot, so the pass runs a wrapper entry
    point that encodes the shader's result (appended after the code, one per pixel shader). With blending the
    view would blend decoded values: that is refused rather than approximated."""
    out, done = [], set()
    for tech in eff.techniques:
        for ps in tech.passes:
            if not ps.srgb_write or ps.render_targets or ps.compute_shader or not _sdr(eff):
                continue
            if ps.blend:
                raise FxError(f"pass {ps.name}: SRGBWriteEnable with blending into the back buffer is outside the "
                              "harness's supported subset (its float back buffer has no sRGB view to blend in)",
                              ps.where)
            name = ps.pixel_shader
            wrapper = f"__ssilvb_srgbw_{name}"
            if name not in done:
                out.append(_encode_wrapper(p, name, wrapper, ps.where))
                done.add(name)
            ps.pixel_shader = wrapper
    return "".join(out)


def _encode_wrapper(p: _Parser, name: str, wrapper: str, where: str) -> str:
    toks, depth = p.toks, 0
    for i, t in enumerate(toks):
        if t.text in ("{", "("):
            depth += 1
        elif t.text in ("}", ")"):
            depth -= 1
        elif depth == 0 and t.text == name and i > 0 and toks[i - 1].kind == "id" and \
                i + 1 < len(toks) and toks[i + 1].text == "(":
            at = p.i
            p.i = i + 1
            args, close = _call_args(p)
            p.i = at
            j = close + 1
            semantic = ""
            if j + 1 < len(toks) and toks[j].text == ":":
                semantic = f" : {toks[j + 1].text}"
                j += 2
            if j >= len(toks) or toks[j].text != "{":
                continue  # a prototype
            params, names = [], []
            for a, b in args:
                words = [x.text for x in toks[a:b]]
                if not words:
                    continue
                if "out" in words or "inout" in words:
                    raise FxError(f"{name}: SRGBWriteEnable on a pixel shader with out parameters is outside the "
                                  "harness's supported subset", where)
                params.append(p.pre.text[toks[a].start:toks[b - 1].end])
                cut = words.index(":") if ":" in words else len(words)
                names.append(words[cut - 1])
            ret = toks[i - 1].text
            return (f"\n{ret} {wrapper}({', '.join(params)}){semantic} "
                    f"{{ return __ssilvb_srgb_encode({name}({', '.join(names)})); }}\n")
    raise FxError(f"SRGBWriteEnable: no definition of the pixel shader {name}", where)


def _call_args(p: _Parser) -> tuple[list[tuple[int, int]], int]:
    """The argument token ranges [start, end) of the call whose "(" is at p.i, and the index of its ")"."""
    j, depth, args, start = p.i, 0, [], p.i + 1
    while j < len(p.toks):
        x = p.toks[j].text
        if x in ("(", "[", "{"):
            depth += 1
        elif x in (")", "]", "}"):
            depth -= 1
            if depth == 0:
                args.append((start, j))
                return args, j
        elif x == "," and depth == 1:
            args.append((start, j))
            start = j + 1
        j += 1
    raise FxError("unclosed call", p.where(p.toks[p.i]))


def _rewrite_store(p: _Parser, t: Tok, eff: Effect, edits: list) -> None:
    """tex2Dstore(storage, coords, value) -> (storage[uint2(coords)] = (value)) (an RWTexture2D write), by
    small edits around the arguments, which keep their own rewrites."""
    if p.peek() is None or p.peek().text != "(":
        return
    args, close = _call_args(p)
    if len(args) != 3:
        raise FxError("tex2Dstore(storage, coords, value) takes three arguments", p.where(t))
    a, b = args[0]
    name = p.toks[a].text if b - a == 1 else ""
    if name not in eff.storages:
        raise FxError(f"tex2Dstore on {p.toks[a].text!r}: the harness supports it on storage objects declared at "
                      "file scope", p.where(t))
    edits.append((t.start, p.toks[args[1][0]].start, f"({name}[uint2("))
    edits.append((p.toks[args[1][1]].start, p.toks[args[1][1]].end, ")] = ("))
    edits.append((p.toks[close].start, p.toks[close].end, "))"))


def _declare_storages(eff: Effect, edits: list) -> None:
    for i, (a, b, rep) in enumerate(edits):
        if rep.startswith("\0storage:"):
            st = eff.storages[rep[len("\0storage:"):]]
            tex = eff.textures.get(st.texture)
            if tex is None or tex.semantic is not None:
                raise FxError(f"storage {st.name} names {st.texture!r}, which is not a texture the effect "
                              "declares with a size", st.where)
            elem = {"R32I": "int4", "R32U": "uint4"}.get(tex.format, "float4")
            edits[i] = (a, b, f'[[vk::binding({st.binding}, 0)]] [[vk::image_format("{_STORAGE_FORMAT[tex.format]}")]] '
                              f"RWTexture2D<{elem}> {st.name};")


def _numthreads(p: _Parser, eff: Effect, edits: list) -> None:
    """glslang takes a compute entry point's threads per group from [numthreads(x, y, z)] on its definition;
    FX gives them in the pass (CS<8, 8>): the attribute is written before the function."""
    wanted: dict[str, tuple] = {}
    for tech in eff.techniques:
        for ps in tech.passes:
            if ps.compute_shader:
                if wanted.get(ps.compute_shader, ps.threads) != ps.threads:
                    raise FxError(f"{ps.compute_shader} is dispatched with two sizes of thread group "
                                  f"({wanted[ps.compute_shader]} and {ps.threads}): glslang fixes one per entry "
                                  "point", ps.where)
                wanted[ps.compute_shader] = ps.threads
    depth = 0
    for i, t in enumerate(p.toks):
        if t.text in ("{", "("):
            depth += 1
        elif t.text in ("}", ")"):
            depth -= 1
        elif (depth == 0 and t.kind == "id" and t.text in wanted and i > 0 and p.toks[i - 1].kind == "id"
              and i + 1 < len(p.toks) and p.toks[i + 1].text == "("):
            x, y, z = wanted[t.text]
            edits.append((p.toks[i - 1].start, p.toks[i - 1].start, f"[numthreads({x}, {y}, {z})] "))


def _rewrite_gather(p: _Parser, t: Tok, s: Sampler, edits: list) -> None:
    """tex2Dgather(s, uv, comp), tex2DgatherR(s, uv[, offset]) ... -> the prelude's four fetches in D3D's
    order (lower left, lower right, upper right, upper left of the bilinear footprint) with the sampler's
    address modes, by small edits around the arguments (which keep their own rewrites)."""
    args, close = _call_args(p)
    if s.srgb and p.effect_textures.get(s.texture) == "COLOR":
        raise FxError(f"{t.text} through an SRGBTexture sampler of the back buffer is outside the harness's "
                      "supported subset", p.where(t))
    modes = f"{_GATHER_ADDRESS[s.address_u]}, {_GATHER_ADDRESS[s.address_v]}"
    edits.append((t.start, p.toks[args[0][1]].end, f"__ssilvb_gather(__tex_{s.name},"))
    if t.text == "tex2Dgather":
        if len(args) != 3:
            raise FxError("tex2Dgather(sampler, coords, component) takes three arguments", p.where(t))
        tail = f", int2(0, 0), {modes})"
    else:
        if len(args) not in (2, 3):
            raise FxError(f"{t.text}(sampler, coords[, offset]) takes two or three arguments", p.where(t))
        comp = "RGBA".index(t.text[-1])
        if len(args) == 3:  # the offset follows the coordinates: the component goes between
            comma = p.toks[args[1][1]]
            edits.append((comma.start, comma.end, f", {comp},"))
            tail = f", {modes})"
        else:
            tail = f", {comp}, int2(0, 0), {modes})"
    edits.append((p.toks[close].start, p.toks[close].end, tail))


def _check_references(eff: Effect) -> None:
    for s in eff.samplers.values():
        if s.texture not in eff.textures:
            raise FxError(f"sampler {s.name} names undeclared texture {s.texture!r}", s.where)
    for tech in eff.techniques:
        for ps in tech.passes:
            rts = [r for r in ps.render_targets if r is not None]
            if len(rts) != len(ps.render_targets):
                raise FxError(f"pass {ps.name} leaves a gap in its render targets", ps.where)
            for r in rts:
                tex = eff.textures.get(r)
                if tex is None:
                    raise FxError(f"pass {ps.name} renders to undeclared texture {r!r}", ps.where)
                if tex.semantic is not None:
                    raise FxError(f"pass {ps.name} renders to {r}, which is the game's {tex.semantic} buffer",
                                  ps.where)
            sizes = {(eff.textures[r].width, eff.textures[r].height) for r in rts}
            if len(sizes) > 1:
                raise FxError(f"pass {ps.name} renders to targets of different sizes", ps.where)


def _unique(eff: Effect, name: str, where: str) -> None:
    if name in eff.textures or name in eff.samplers or name in eff.uniforms:
        raise FxError(f"{name!r} is declared twice", where)


def _apply(text: str, edits: list[tuple[int, int, str]]) -> str:
    """Apply replacements, keeping every newline so that line i of the result is line i of the input."""
    out, pos = [], 0
    for start, end, rep in sorted(edits):
        out.append(text[pos:start])
        out.append(rep + "\n" * text.count("\n", start, end))
        pos = end
    out.append(text[pos:])
    return "".join(out)


# --------------------------------------------------------------------------------------------------------------
# Values

class _Enum(str):
    """A bare identifier in a state or annotation (POINT, CLAMP, a texture name...)."""


def _number(text: str, where: str):
    t = text.rstrip("fFhHuUlL") if not text.lower().startswith("0x") else text.rstrip("uUlL")
    try:
        if t.lower().startswith("0x"):
            return int(t, 16)
        if any(c in t for c in ".eE"):
            return float(t)
        return int(t)
    except ValueError:
        raise FxError(f"bad number {text!r}", where) from None


def _arith(op: str, a, b, where: str):
    if isinstance(a, list) or isinstance(b, list):
        la = a if isinstance(a, list) else [a] * len(b)
        lb = b if isinstance(b, list) else [b] * len(a)
        if len(la) != len(lb):
            raise FxError("vector sizes differ in arithmetic", where)
        return [_arith(op, x, y, where) for x, y in zip(la, lb, strict=True)]
    for x in (a, b):
        if isinstance(x, (str, bool)):
            raise FxError(f"arithmetic on a non-number ({x!r})", where)
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    if b == 0:
        raise FxError("division by zero in a constant", where)
    if isinstance(a, int) and isinstance(b, int):
        q = abs(a) // abs(b) * (1 if (a >= 0) == (b >= 0) else -1)  # C truncation
        return q if op == "/" else a - q * b
    return a / b if op == "/" else a % b


def _unescape(s: str) -> str:
    s = s.replace(BACKSLASH_MARK, "\\")
    s = re.sub(r"\\(.)", lambda m: {"0": "\0", "n": "\n", "t": "\t"}.get(m.group(1), m.group(1)), s)
    return s.replace(QUOTE_MARK, '"')


def _plain(v):
    if isinstance(v, _Enum):
        return str(v)
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _num_or_fail(v, key: str, where: str):
    if isinstance(v, (int, float)):
        return v
    raise FxError(f"{key} must be a number, got {v!r}", where)


def _coerce(base: str, v):
    if base == "bool":
        return bool(v)
    if base in ("int", "uint"):
        return int(v)
    return float(v)
