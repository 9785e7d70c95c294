"""Bench configurations: a name, an effect file, preprocessor definitions and uniform values.

The quality presets come from SSILVB.fx itself (the items of its SSILVB_Quality combo, "Low (1 x 4)" and
so on): the bench keeps no second table of slices and steps.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .. import fx
from ..errors import HarnessError
from ..preset import read_preset
from ..run import DEFAULT_EFFECT, INCLUDE_DIRS, REPO

GTAO = REPO / "shaders" / "baselines" / "GTAO.fx"
HBIL = REPO / "shaders" / "baselines" / "HBIL.fx"


@dataclass
class Config:
    name: str
    effect: Path = DEFAULT_EFFECT
    defines: dict = field(default_factory=dict)
    uniforms: dict = field(default_factory=dict)
    preset: Path | None = None

    @property
    def technique(self) -> str:
        return {GTAO: "SSILVB_GTAO", HBIL: "SSILVB_HBIL"}.get(self.effect, "SSILVB")


def _quality_items(effect: Path = DEFAULT_EFFECT) -> list[str]:
    eff = fx.load_effect(effect, fx.reshade_macros(64, 64), INCLUDE_DIRS)
    return [item.split()[0] for item in eff.uniforms["SSILVB_Quality"].annotations["ui_items"].split("\0") if item]


def quality_presets(effect: Path = DEFAULT_EFFECT) -> dict[str, int]:
    """{"low": 0, "medium": 1, ...} from the SSILVB_Quality combo of the effect."""
    return {item.lower(): i for i, item in enumerate(_quality_items(effect)) if item != "Custom"}


# Algorithm variants (SSILVB.fx section 1) and skips, by the name the bench gives them.
VARIANTS = {
    "sectors-uniform": {"SSILVB_SECTORS": "1"},
    "rounding-ceil": {"SSILVB_ROUNDING": "1"},
    "rounding-floor": {"SSILVB_ROUNDING": "2"},
    "backface-ray": {"SSILVB_BACKFACE": "1"},
    "thickness-constant": {"SSILVB_THICKNESS_MODEL": "0"},
    "mips-1": {"SSILVB_DEPTH_MIPS": "1"},
    "connect-off": {"SSILVB_CONNECT": "0"},
    "fetchonly": {"SSILVB_FETCH_ONLY": "1"},
}
# Uniform variants, by the name the bench gives them (settings a user may change in ReShade's UI).
UNIFORM_VARIANTS = {
    "continuity-0": {"SSILVB_Continuity": "0"},  # join samples by the thickness test alone
    "continuity-4": {"SSILVB_Continuity": "4"},
}
SKIPS = {"sky": "SSILVB_SKIP_SKY", "fullmask": "SSILVB_SKIP_FULLMASK", "nonew": "SSILVB_SKIP_NONEW",
         "tiny": "SSILVB_SKIP_TINY"}


def builtin() -> dict[str, Config]:
    out: dict[str, Config] = {}
    for q, index in quality_presets().items():
        u = {"SSILVB_Quality": str(index)}
        out[q] = Config(q, uniforms=u)
        out[f"{q}-half"] = Config(f"{q}-half", defines={"SSILVB_HALF_RES": "1"}, uniforms=u)
        # AO alone, against GTAO at the same slices and steps (both with SSILVB_FEATURES 0).
        out[f"ao-{q}"] = Config(f"ao-{q}", defines={"SSILVB_FEATURES": "0"}, uniforms=u)
        out[f"gtao-{q}"] = Config(f"gtao-{q}", GTAO, {"SSILVB_FEATURES": "0"}, u)
        out[f"hbil-{q}"] = Config(f"hbil-{q}", HBIL, {}, u)
        for v, d in VARIANTS.items():
            out[f"{q}-{v}"] = Config(f"{q}-{v}", defines=d, uniforms=u)
        for v, d in UNIFORM_VARIANTS.items():
            out[f"{q}-{v}"] = Config(f"{q}-{v}", uniforms={**u, **d})
        out[f"ao-{q}-fetchonly"] = Config(f"ao-{q}-fetchonly", defines={"SSILVB_FEATURES": "0",
                                                                        "SSILVB_FETCH_ONLY": "1"}, uniforms=u)
        for s, macro in SKIPS.items():
            out[f"{q}-noskip-{s}"] = Config(f"{q}-noskip-{s}", defines={macro: "0"}, uniforms=u)
    # The effect at zero strength: the presented frame itself, the baseline every final-frame error must beat.
    out["off"] = Config("off", uniforms={"SSILVB_AOStrength": "0", "SSILVB_IndirectStrength": "0"})
    # Dense sampling, far beyond any preset: what the bitmask converges to (Quality Custom, 16 x 32).
    custom = _quality_items().index("Custom")
    out["dense"] = Config("dense", uniforms={"SSILVB_Quality": str(custom), "SSILVB_CustomSlices": "16",
                                             "SSILVB_CustomSteps": "32"})
    return out


DEFAULT_SET = ["low", "medium", "high", "ultra", "medium-half", "ao-medium", "gtao-medium", "hbil-medium",
               "medium-sectors-uniform", "medium-rounding-ceil", "medium-backface-ray", "medium-thickness-constant",
               "medium-connect-off",
               "medium-fetchonly", "ao-medium-fetchonly", "medium-noskip-sky", "medium-noskip-fullmask",
               "medium-noskip-nonew", "medium-noskip-tiny"]


def resolve(names: list[str] | None) -> list[Config]:
    """Configurations by name; a path to a ReShadePreset.ini is a configuration named after the file."""
    table = builtin()
    out = []
    for name in names or DEFAULT_SET:
        if name.endswith(".ini"):
            p = Path(name)
            read_preset(p)  # fails early with the file and line
            out.append(Config(p.stem, preset=p))
        elif name in table:
            out.append(table[name])
        else:
            raise HarnessError(f"unknown bench configuration {name!r}; known: {', '.join(sorted(table))}, "
                               "or a path to a ReShadePreset.ini")
    return out
