"""ReShadePreset.ini files: the same file works in ReShade and in the harness.

Format (crosire/reshade: source/ini_file.cpp and runtime.cpp): `key=value` lines; keys before any section
belong to the root (`Techniques=SSILVB@SSILVB.fx,...`, `TechniqueSorting=...`,
`PreprocessorDefinitions=A=1,B=2`); each effect has a section named after its file (`[SSILVB.fx]`) with
`UniformName=value` (vectors comma-separated) and optionally its own `PreprocessorDefinitions=`.
Per-effect definitions take precedence over the root's.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from .errors import PresetError

MAX_PRESET_BYTES = 1 << 20


@dataclass
class Preset:
    path: str
    root: dict = field(default_factory=dict)       # key -> (value, line)
    sections: dict = field(default_factory=dict)   # section -> {key: (value, line)}

    def definitions(self, effect_file: str) -> dict[str, str]:
        """Preprocessor definitions for `effect_file`: the root's, overridden by the effect section's."""
        out: dict[str, str] = {}
        for table in (self.root, self.sections.get(effect_file, {})):
            if "PreprocessorDefinitions" in table:
                value, line = table["PreprocessorDefinitions"]
                out.update(_split_definitions(value, f"{self.path}:{line}"))
        return out

    def uniforms(self, effect_file: str) -> dict[str, tuple[str, str]]:
        """Uniform name -> (raw value, 'file:line') from the effect's section."""
        return {k: (v, f"{self.path}:{n}") for k, (v, n) in self.sections.get(effect_file, {}).items()
                if k != "PreprocessorDefinitions"}


def _split_definitions(value: str, where: str) -> dict[str, str]:
    out = {}
    for item in value.split(","):
        item = item.strip()
        if not item:
            continue
        name, _, val = item.partition("=")
        if not name.strip():
            raise PresetError(f"{where}: empty name in PreprocessorDefinitions")
        out[name.strip()] = val.strip() if val.strip() else "1"
    return out


def read_preset(path: str | Path) -> Preset:
    path = Path(path)
    if not path.is_file():
        raise PresetError(f"{path}: preset file not found")
    if path.stat().st_size > MAX_PRESET_BYTES:
        raise PresetError(f"{path}: larger than 1 MiB, not a preset")
    try:
        text = path.read_bytes().decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise PresetError(f"{path}: not UTF-8 text ({e})") from None
    preset = Preset(str(path))
    table = preset.root
    for n, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s or s.startswith(("#", ";")):
            continue
        if s.startswith("["):
            if not s.endswith("]") or len(s) < 3:
                raise PresetError(f"{path}:{n}: malformed section header {s!r}")
            table = preset.sections.setdefault(s[1:-1].strip(), {})
            continue
        key, eq, value = s.partition("=")
        if not eq or not key.strip():
            raise PresetError(f"{path}:{n}: expected key=value, found {s!r}")
        table[key.strip()] = (value.strip(), n)
    return preset
