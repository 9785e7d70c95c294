"""Bench configurations: a name, an effect file, preprocessor definitions and uniform values.

CONFIGS_LIST is the one list of them, each with what it measures (`ssilvb bench --list` prints it, and
README.md's list is generated from it by `python -m harness.bench.configs`). Families marked with <q> exist for
every quality preset; the quality presets come from SSILVB.fx itself (the items of its SSILVB_Quality combo,
"Low (1 x 4)" and so on), so the bench keeps no second table of slices and steps.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .. import fx
from ..errors import HarnessError
from ..preset import read_preset
from ..run import DEFAULT_EFFECT, INCLUDE_DIRS, REPO, RESHADE_HEADERS

GTAO = REPO / "shaders" / "baselines" / "GTAO.fx"
HBIL = REPO / "shaders" / "baselines" / "HBIL.fx"


@dataclass
class Config:
    name: str
    effect: Path = DEFAULT_EFFECT
    defines: dict = field(default_factory=dict)
    uniforms: dict = field(default_factory=dict)
    preset: Path | None = None
    doc: str = ""
    technique_name: str | None = None  # None: the first the effect declares
    outputs: dict = field(default_factory=dict)  # result name -> (texture, channels, invert): a foreign effect's

    @property
    def technique(self) -> str:
        """The technique it runs: the one named, else the one the effect declares first (the one ReShade's
        list and the harness run)."""
        return self.technique_name or _effect(self.effect).technique().name


_EFFECTS: dict = {}


def _effect(path: Path):
    if path not in _EFFECTS:
        _EFFECTS[path] = fx.load_effect(path, fx.reshade_macros(64, 64), [*INCLUDE_DIRS, RESHADE_HEADERS])
    return _EFFECTS[path]


def _quality_items(effect: Path = DEFAULT_EFFECT) -> list[str]:
    return [item.split()[0] for item in _effect(effect).uniforms["SSILVB_Quality"].annotations["ui_items"].split("\0")
            if item]


def quality_presets(effect: Path = DEFAULT_EFFECT) -> dict[str, int]:
    """{"low": 0, "medium": 1, ...} from the SSILVB_Quality combo of the effect."""
    return {item.lower(): i for i, item in enumerate(_quality_items(effect)) if item != "Custom"}


# (name pattern, qualities it exists for, effect, definitions, uniforms, what it measures). "<q>" is replaced by
# each quality's name; the quality's own uniform is added. "all": every quality preset of the effect.
_FAMILIES = [
    ("<q>", "all", DEFAULT_EFFECT, {}, {}, "the effect's defaults at that quality"),
    ("<q>-half", "all", DEFAULT_EFFECT, {"SSILVB_HALF_RES": "1"}, {}, "the slice pass at half resolution"),
    ("<q>-classic", "all", DEFAULT_EFFECT, {}, {"SSILVB_Composite": "1"},
     "the classic composite: the frame times the occlusion plus a bounce in the frame's colour"),
    ("<q>-mips-1", "all", DEFAULT_EFFECT, {"SSILVB_DEPTH_MIPS": "1"}, {}, "full-resolution depth for every sample"),
    ("<q>-boxmips", "all", DEFAULT_EFFECT, {"_SSILVB_DEPTH_FILTER": "0"}, {},
     "far samples read the runtime's box-filtered depth mips (the default reads full-resolution depth at the "
     "centre of their coarse texel)"),
    ("ao-<q>", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0"}, {}, "AO only, against gtao-<q>"),
    ("<q>-round", "all", DEFAULT_EFFECT, {"_SSILVB_SECTOR_COVER": "0.5"}, {},
     "a sector taken when half of it is covered (rounded; the default takes it at a twentieth)"),
    ("ao-<q>-round", ("medium", "ultra"), DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_SECTOR_COVER": "0.5"}, {},
     "AO only, sectors rounded"),
    ("ao-<q>-radius-clip", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_RADIUS_CLIP": "1"}, {},
     "AO only, the first sample beyond the radius occluding the surface up to it (an experiment)"),
    ("ao-<q>-radius-clip-mid", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_RADIUS_CLIP": "2"}, {},
     "AO only, the first sample beyond the radius occluding half the way to it where it comes no further from the "
     "camera than the thickness (an experiment)"),
    ("<q>-thickness-back-0.2", "all", DEFAULT_EFFECT, {"_SSILVB_BACK_GROWTH": "0.2"}, {},
     "wide surfaces' back faces max(Thickness, 0.2 z) deep, their joins as before (an experiment)"),
    ("ao-<q>-thickness-back-0.2", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_BACK_GROWTH": "0.2"}, {},
     "AO only, wide surfaces' back faces max(Thickness, 0.2 z) deep (an experiment)"),
    ("ao-<q>-thickness-back-0.2-half", "all", DEFAULT_EFFECT,
     {"SSILVB_FEATURES": "0", "_SSILVB_BACK_GROWTH": "0.2", "_SSILVB_THICKNESS_HALF_WIDTH": "1"}, {},
     "AO only, wide surfaces' back faces 0.2 z deep and a line leaving the screen on one side taking twice the "
     "other side's half-width (an experiment)"),
    ("gtao-<q>", "all", GTAO, {"SSILVB_FEATURES": "0"}, {}, "the GTAO baseline (horizons), AO only"),
    ("gtao-<q>-radius-clip", "all", GTAO, {"SSILVB_FEATURES": "0", "_SSILVB_RADIUS_CLIP": "1"}, {},
     "the GTAO baseline with the radius clip of ao-<q>-radius-clip: the first sample beyond the radius raises the "
     "horizon part way to its own angle (an experiment)"),
    ("hbil-<q>", "all", HBIL, {}, {}, "the HBIL baseline (horizons with indirect light)"),
    ("<q>-fetchonly", ("medium",), DEFAULT_EFFECT, {"_SSILVB_FETCH_ONLY": "1"}, {},
     "the slice pass's fetch-only twin: its memory floor (roofline)"),
    ("ao-<q>-fetchonly", ("medium",), DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_FETCH_ONLY": "1"}, {},
     "the AO-only slice pass's fetch-only twin"),
    ("<q>-indirect-ao-radius", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_IndirectRadius": "0.05"},
     "indirect light gathered within the AO radius only (no far steps)"),
    ("<q>-indirect-4", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_IndirectRadius": "4"},
     "indirect light gathered out to 4 m (the default is 10 m)"),
    ("<q>-indirect-8", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_IndirectRadius": "8"},
     "indirect light gathered out to 8 m (the default before far samples lit down to the edge)"),
    ("<q>-indirect-16", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_IndirectRadius": "16"},
     "indirect light gathered out to 16 m"),
    ("<q>-narrow", ("medium",), DEFAULT_EFFECT, {"_SSILVB_WIDE_TAPS": "0"}, {},
     "indirect light denoised by the 5 x 5 kernel alone (the default adds its own wider one)"),
    ("<q>-wide-4", ("medium",), DEFAULT_EFFECT, {"_SSILVB_WIDE_TAPS": "6", "_SSILVB_WIDE_SIGMA": "4.0"}, {},
     "indirect light's own kernel at sigma 4 px, 6 taps a side (the default: 6 px, 9)"),
    ("<q>-wide-8", ("medium",), DEFAULT_EFFECT, {"_SSILVB_WIDE_TAPS": "12", "_SSILVB_WIDE_SIGMA": "8.0"}, {},
     "indirect light's own kernel at sigma 8 px, 12 taps a side"),
    ("<q>-frame-ambient", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_AmbientSource": "2"},
     "directional ambient weighted by the frame's colour in each direction"),
    ("<q>-ambient-sky", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_AmbientLevelSource": "1"},
     "the ambient level read from the sky alone"),
    ("<q>-ambient-dark", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_AmbientLevelSource": "2"},
     "the ambient level read from the darkest surfaces alone"),
    ("<q>-albedo-0.4", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_Albedo": "0.4"}, "typical albedo 0.4 (default 0.5)"),
    ("<q>-albedo-0.6", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_Albedo": "0.6"}, "typical albedo 0.6 (default 0.5)"),
    ("<q>-thickness-constant", "all", DEFAULT_EFFECT, {"_SSILVB_THICKNESS_MODEL": "0"}, {},
     "the paper's constant thickness"),
    ("<q>-noedge", "all", DEFAULT_EFFECT, {"_SSILVB_OFFSCREEN_EDGE": "0"}, {},
     "a slice side ends at its last sample on screen (the default takes one more at the screen's edge)"),
    ("<q>-continuity-asym", ("medium", "ultra"), DEFAULT_EFFECT, {"_SSILVB_CONTINUITY_RECEDING": "0.5"},
     {"SSILVB_Continuity": "4"}, "continuity 4 for a sample nearer than the one before, 2 for one farther"),
    ("ao-<q>-continuity-asym", ("medium", "ultra"), DEFAULT_EFFECT,
     {"SSILVB_FEATURES": "0", "_SSILVB_CONTINUITY_RECEDING": "0.5"}, {"SSILVB_Continuity": "4"},
     "AO only, continuity 4 nearer and 2 farther"),
    ("<q>-continuity-wide-2", "all", DEFAULT_EFFECT, {"_SSILVB_CONTINUITY_WIDE": "2"}, {},
     "a nearer sample joined at twice the continuity's slope where it lies on a surface wider than the thickness's "
     "cap (the default: 1.5 times)"),
    ("ao-<q>-continuity-wide-2", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_CONTINUITY_WIDE": "2"},
     {}, "AO only, a nearer wide sample joined at twice the slope (the default: 1.5 times)"),
    ("<q>-no-continuity-wide", "all", DEFAULT_EFFECT, {"_SSILVB_CONTINUITY_WIDE": "1"}, {},
     "every sample joined at the continuity's slope alone (the default takes 1.5 times it for a nearer sample on a "
     "surface wider than the thickness's cap)"),
    ("ao-<q>-no-continuity-wide", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_CONTINUITY_WIDE": "1"},
     {}, "AO only, every sample joined at the continuity's slope alone"),
    ("<q>-thickness-sides", "all", DEFAULT_EFFECT, {"_SSILVB_THICKNESS_SIDES": "1"}, {},
     "the thickness bounded, where a surface ends in a fall, by the side face the frame would show (a board seen "
     "face-on), a board's sample as deep as the surface it stands for (the default takes the surface's extent "
     "alone)"),
    ("ao-<q>-thickness-sides", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_THICKNESS_SIDES": "1"},
     {}, "AO only, the thickness bounded by the side face the frame would show, a board's sample as deep as the "
     "surface it stands for"),
    ("ao-<q>-wide-footprint", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_WIDE_FOOTPRINT": "3"}, {},
     "AO only, a wide surface's sample as deep as 3 times the depth a surface at the joins' slope spans over its step "
     "from the previous sample, beyond the cap up to z (an experiment)"),
    ("ao-<q>-thickness-infinite", "all", DEFAULT_EFFECT, {"SSILVB_FEATURES": "0", "_SSILVB_THICKNESS_MODEL": "0"},
     {"SSILVB_Thickness": "10"}, "AO only, every sample 10 m thick: the bitmask with a horizon's thickness"),
    ("<q>-thickness-sides-no-footprint", "all", DEFAULT_EFFECT,
     {"_SSILVB_THICKNESS_SIDES": "1", "_SSILVB_SIDE_FOOTPRINT": "0"}, {},
     "the side-face bound without a board's footprint (a board's sample as deep as the bound alone)"),
    ("<q>-thickness-growing", "all", DEFAULT_EFFECT, {"_SSILVB_THICKNESS_MODEL": "1"}, {},
     "every sample max(Thickness, 0.1 z) thick (the default takes its surface's extent across the screen where "
     "that is less)"),
    ("ao-<q>-thickness-growing", ("medium", "ultra"), DEFAULT_EFFECT,
     {"SSILVB_FEATURES": "0", "_SSILVB_THICKNESS_MODEL": "1"}, {}, "AO only, the growing thickness"),
    ("<q>-thickness-0.2-join", ("medium", "ultra"), DEFAULT_EFFECT,
     {"_SSILVB_THICKNESS_GROWTH": "0.2", "_SSILVB_THICKNESS_JOIN": "0.5"}, {},
     "the thickness's cap growing twice as fast, max(Thickness, 0.2 z), samples joined within half the thickness"),
    ("ao-<q>-thickness-0.2-join", ("medium", "ultra"), DEFAULT_EFFECT,
     {"SSILVB_FEATURES": "0", "_SSILVB_THICKNESS_GROWTH": "0.2", "_SSILVB_THICKNESS_JOIN": "0.5"}, {},
     "AO only, cap max(Thickness, 0.2 z), joined within half the thickness"),
    ("<q>-thickness-0.05", "all", DEFAULT_EFFECT, {"_SSILVB_THICKNESS_GROWTH": "0.05"}, {},
     "the thickness's cap growing half as fast with distance: max(Thickness, 0.05 z)"),
    # The planes beyond the screen's edge are the default since the held-out scenes of README's "What the frame
    # lacks"; each configuration below sets both switches, so that it means what it meant before.
    ("<q>-no-edge-plane", "all", DEFAULT_EFFECT, {"_SSILVB_EDGE_PLANE": "0", "_SSILVB_EDGE_PLANE_AO": "0"}, {},
     "without the planes beyond the screen's edge: only what the samples on screen found (the default before)"),
    ("ao-<q>-no-edge-plane", ("medium", "ultra"), DEFAULT_EFFECT,
     {"SSILVB_FEATURES": "0", "_SSILVB_EDGE_PLANE_AO": "0"}, {}, "AO only, without the plane beyond the screen's edge"),
    ("gtao-<q>-no-edge-plane", ("medium", "ultra"), GTAO, {"SSILVB_FEATURES": "0", "_SSILVB_EDGE_PLANE_AO": "0"}, {},
     "the GTAO baseline without the plane beyond the screen's edge"),
    ("hbil-<q>-no-edge-plane", ("medium",), HBIL, {"_SSILVB_EDGE_PLANE": "0", "_SSILVB_EDGE_PLANE_AO": "0"}, {},
     "the HBIL baseline without the planes beyond the screen's edge"),
    ("<q>-edge-plane", ("medium",), DEFAULT_EFFECT, {"_SSILVB_EDGE_PLANE": "1", "_SSILVB_EDGE_PLANE_AO": "0"}, {},
     "where a slice leaves the screen, the surface at the edge taken to go on beyond it as a plane, occluding "
     "ambient light and lighting, but not AO"),
    ("<q>-edge-plane-end", ("medium",), DEFAULT_EFFECT, {"_SSILVB_EDGE_PLANE": "2", "_SSILVB_EDGE_PLANE_AO": "0"}, {},
     "the same plane also where a side's march ends on screen, from its last sample (not for AO)"),
    ("hbil-<q>-edge-plane", ("medium",), HBIL, {"_SSILVB_EDGE_PLANE": "1", "_SSILVB_EDGE_PLANE_AO": "0"}, {},
     "the HBIL baseline with the same plane beyond the screen's edge (not for AO)"),
    ("ao-<q>-edge-plane-ao", ("medium", "ultra"), DEFAULT_EFFECT,
     {"SSILVB_FEATURES": "0", "_SSILVB_EDGE_PLANE_AO": "1"}, {},
     "AO only, the plane beyond the screen's edge occluding AO within the AO radius (as ao-<q>)"),
    ("gtao-<q>-edge-plane-ao", ("medium", "ultra"), GTAO, {"SSILVB_FEATURES": "0", "_SSILVB_EDGE_PLANE_AO": "1"}, {},
     "the GTAO baseline with the same plane occluding AO (as gtao-<q>)"),
    ("<q>-edge-plane-ao", ("medium",), DEFAULT_EFFECT, {"_SSILVB_EDGE_PLANE": "0", "_SSILVB_EDGE_PLANE_AO": "1"}, {},
     "the plane beyond the screen's edge occluding AO within the AO radius, not light and ambient"),
    ("<q>-edge-plane-both", ("medium",), DEFAULT_EFFECT,
     {"_SSILVB_EDGE_PLANE": "1", "_SSILVB_EDGE_PLANE_AO": "1"}, {},
     "the plane beyond the screen's edge for light and ambient (<q>-edge-plane) and for AO (<q>-edge-plane-ao): "
     "the default"),
    ("<q>-far-bitmask", ("medium",), DEFAULT_EFFECT, {"_SSILVB_FAR_HORIZON": "0"}, {},
     "samples beyond the AO radius light the sectors of their bitmask only (the default: down to the edge)"),
    ("<q>-continuity-0", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_Continuity": "0"},
     "samples joined by the thickness test alone"),
    ("<q>-continuity-4", ("medium",), DEFAULT_EFFECT, {}, {"SSILVB_Continuity": "4"}, "a steeper continuity slope"),
]
_SKIPS = {"sky": "_SSILVB_SKIP_SKY", "fullmask": "_SSILVB_SKIP_FULLMASK", "nonew": "_SSILVB_SKIP_NONEW",
          "tiny": "_SSILVB_SKIP_TINY"}
for _skip, _macro in _SKIPS.items():
    _FAMILIES.append((f"<q>-noskip-{_skip}", ("medium",), DEFAULT_EFFECT, {_macro: "0"}, {},
                      f"the {_skip} skip switched off, to measure what it saves"))


def _configs_list() -> list[Config]:
    out = []
    qualities = quality_presets()
    for pattern, which, effect, defines, uniforms, doc in _FAMILIES:
        for q, index in qualities.items():
            if which == "all" or q in which:
                out.append(Config(pattern.replace("<q>", q), effect, dict(defines),
                                  {"SSILVB_Quality": str(index), **uniforms}, doc=doc))
    custom = str(_quality_items().index("Custom"))
    dense = {"SSILVB_Quality": custom, "SSILVB_CustomSlices": "16", "SSILVB_CustomSteps": "32",
             "SSILVB_CustomFarSteps": "16"}
    out.append(Config("dense", uniforms=dense, doc="16 slices x 32 steps (+16 far): what the bitmask converges to"))
    out.append(Config("dense-boxmips", defines={"_SSILVB_DEPTH_FILTER": "0"}, uniforms=dense,
                      doc="dense with far samples reading the box-filtered depth mips"))
    out.append(Config("dense-mips-1", defines={"SSILVB_DEPTH_MIPS": "1"}, uniforms=dense,
                      doc="dense with full-resolution depth for every sample"))
    for cover in ("0.05", "0.25"):
        out.append(Config(f"dense-cover-{cover}", defines={"_SSILVB_SECTOR_COVER": cover}, uniforms=dense,
                          doc=f"dense with a sector taken when {cover} of it is covered (at 32 steps the default "
                              "takes it at a half; the presets' 12 steps or fewer at a twentieth)"))
    out.append(Config("off", uniforms={"SSILVB_AOStrength": "0", "SSILVB_IndirectStrength": "0"},
                      doc="the presented frame untouched (Medium at zero strength): the baseline for final-frame "
                          "errors; its AO and indirect columns are Medium's, computed but not applied"))
    return out


CONFIGS_LIST: list[Config] = []


def builtin() -> dict[str, Config]:
    if not CONFIGS_LIST:
        CONFIGS_LIST.extend(_configs_list())
    return {c.name: c for c in CONFIGS_LIST}


DEFAULT_SET = ["low", "medium", "high", "ultra", "medium-half", "medium-classic", "ao-medium", "gtao-medium",
               "hbil-medium", "medium-indirect-ao-radius", "medium-fetchonly", "ao-medium-fetchonly", "off"]


def resolve(names: list[str] | None) -> list[Config]:
    """Configurations by name; a path to a ReShadePreset.ini is a configuration named after the file."""
    table = builtin()
    out = []
    for name in names or DEFAULT_SET:
        if ".fx" in name and not name.endswith(".ini"):
            out.append(fx_config(name))
        elif name.endswith(".ini"):
            p = Path(name)
            read_preset(p)  # fails early with the file and line
            out.append(Config(p.stem, preset=p, doc=f"the preset {p}"))
        elif name in table:
            out.append(table[name])
        else:
            raise HarnessError(f"unknown bench configuration {name!r} (`ssilvb bench --list` lists them), "
                               "or a path to a ReShadePreset.ini")
    return out


_CHANNELS = {"r": 0, "g": 1, "b": 2, "a": 3, "x": 0, "y": 1, "z": 2, "w": 3}


def fx_config(spec: str) -> Config:
    """Any effect as a configuration: `FILE.fx[@Technique][?Uniform=Value,...][#result=[1-]Texture.channels ...]`,
    e.g. `MXAO.fx@MXAO?MXAO_SAMPLE_RADIUS=2#ao=MXAO_ColorTex.a`. The mapping says where the bench reads a result
    the effect does not declare itself (`ao`: visibility, 1 unoccluded, or `1-` before an occlusion channel;
    `indirect`: light, rgb); a result at another size is resampled to the frame's."""
    path_part, *maps = spec.split("#")
    path_part, _, query = path_part.partition("?")
    path_text, _, technique = path_part.partition("@")
    path = Path(path_text)
    if path.suffix.lower() != ".fx" or not path.is_file():
        raise HarnessError(f"bench configuration {spec!r}: {path} is not an .fx file")
    uniforms = {}
    for item in filter(None, query.split(",")):
        k, eq, v = item.partition("=")
        if not eq or not k:
            raise HarnessError(f"bench configuration {spec!r}: expected ?Uniform=Value,..., found {item!r}")
        uniforms[k] = v
    outputs = {}
    for m in maps:
        result, eq, target = m.partition("=")
        invert = target.startswith("1-")
        tex, dot, chans = target[2 if invert else 0:].rpartition(".")
        if not eq or not dot or not tex or not chans or any(c not in _CHANNELS for c in chans.lower()):
            raise HarnessError(f"bench configuration {spec!r}: expected #result=Texture.channels (channels of "
                               f"rgba or xyzw), found {m!r}")
        outputs[result] = (tex, [_CHANNELS[c] for c in chans.lower()], invert)
    path = path.resolve()
    eff = _effect(path)  # parsed once: Config.technique reads the same
    tech = eff.technique(technique or None)
    for result, (tex, _, _) in outputs.items():
        if tex not in eff.textures:
            raise HarnessError(f"bench configuration {spec!r}: {path.name} declares no texture {tex!r} for "
                               f"{result} (it has: {', '.join(eff.textures)})")
    for u in uniforms:
        if u not in eff.uniforms:
            raise HarnessError(f"bench configuration {spec!r}: {path.name} declares no uniform {u!r}")
    name = path.stem + (f"@{technique}" if technique else "") + (f"?{query}" if query else "")
    return Config(name, path, {}, uniforms, None, f"{path.name}, technique {tech.name}",
                  tech.name if technique else None, outputs)


def listing(markdown: bool = False) -> str:
    """The configurations and what each measures, for `ssilvb bench --list` and README.md."""
    rows = builtin().values()
    if not markdown:
        width = max(len(c.name) for c in rows)
        return "\n".join(f"{c.name:{width}}  {c.doc}" for c in rows)
    return "\n".join(["| configuration | what it measures |", "| --- | --- |"]
                     + [f"| `{c.name}` | {c.doc} |" for c in rows])


if __name__ == "__main__":
    print(listing(markdown=True))
