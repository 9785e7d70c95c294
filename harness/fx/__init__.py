"""The FX front end: preprocess an effect, parse its declarations, compile its entry points to SPIR-V.
It never touches Vulkan; `harness.gpu` runs what it produces."""
from __future__ import annotations

from pathlib import Path

from .hlsl import Module, compile_technique, emit
from .parse import Effect, Pass, Sampler, Technique, Texture, Uniform, parse
from .preprocess import Preprocessed, preprocess, reshade_macros, source_fingerprint


def load_effect(path: str | Path, definitions: dict[str, str], include_dirs=()) -> Effect:
    """Preprocess and parse `path` with the given macro definitions (ReShade's own come from
    `reshade_macros`)."""
    pre = preprocess(Path(path), definitions, list(include_dirs))
    return parse(pre, str(path))


__all__ = ["Effect", "Module", "Pass", "Preprocessed", "Sampler", "Technique", "Texture", "Uniform",
           "compile_technique", "emit", "load_effect", "parse", "preprocess", "reshade_macros", "source_fingerprint"]
