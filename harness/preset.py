"""ReShadePreset.ini files: the same file works in ReShade and in the harness.

Format (crosire/reshade: source/ini_file.cpp and runtime.cpp): `key=value` lines; keys before any section
belong to the root (`Techniques=SSILVB@SSILVB.fx,...`, `TechniqueSorting=...`,
`PreprocessorDefinitions=A=1,B=2`); each effect has a section named after its file (`[SSILVB.fx]`) with
`UniformName=value` (floats with six decimals, vectors comma-separated, booleans 0/1) and optionally its own
`PreprocessorDefinitions=`. Per-effect definitions take precedence over the root's.

The reader keeps every line, so writing a file back reproduces it byte for byte; `set` changes a value in
place (or adds it to its section) and formats it as ReShade does.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from .errors import PresetError
from .io import write_text

MAX_PRESET_BYTES = 1 << 20


@dataclass
class Preset:
    path: str
    root: dict = field(default_factory=dict)       # key -> (value, line)
    sections: dict = field(default_factory=dict)   # section -> {key: (value, line)}
    lines: list = field(default_factory=list)      # the file as read: (section or None, key or None, text)
    newline: str = "\n"
    bom: bool = False
    final_newline: bool = True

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
                if k != "PreprocessorDefinitions" and not _HOTKEY.fullmatch(f"{k}={v}")}

    # writing ---------------------------------------------------------------------------------------------------
    def set(self, section: str | None, key: str, value) -> None:
        """Set `key` in `section` (None: the root) to `value`, formatted as ReShade writes it."""
        text = format_value(value)
        table = self.root if section is None else self.sections.setdefault(section, {})
        for i, (sec, k, _) in enumerate(self.lines):
            if sec == section and k == key:
                self.lines[i] = (sec, k, f"{key}={text}")
                table[key] = (text, i + 1)
                return
        # Append at the end of the section (root keys go before the first section).
        if section is None:
            at = next((i for i, (sec, k, t) in enumerate(self.lines) if t.startswith("[")), len(self.lines))
            while at > 0 and self.lines[at - 1][2] == "":
                at -= 1
        elif section in {sec for sec, _, _ in self.lines if sec is not None}:
            at = max(i for i, (sec, _, _) in enumerate(self.lines) if sec == section) + 1
            while self.lines[at - 1][2] == "":
                at -= 1
        else:
            if self.lines and self.lines[-1][2] != "":
                self.lines.append((None if not self.sections else section, None, ""))
            self.lines.append((section, None, f"[{section}]"))
            at = len(self.lines)
        self.lines.insert(at, (section, key, f"{key}={text}"))
        table[key] = (text, at + 1)

    def text(self) -> str:
        body = self.newline.join(t for _, _, t in self.lines)
        return ("\ufeff" if self.bom else "") + body + (self.newline if self.final_newline and self.lines else "")

    def write(self, path: str | Path | None = None) -> Path:
        """Write atomically (to a temporary file, then renamed over the target)."""
        return write_text(path or self.path, self.text())


def format_value(value) -> str:
    """ReShade's formatting: floats with six decimals, booleans 0/1, vectors comma-separated."""
    if isinstance(value, (list, tuple)):
        return ",".join(format_value(v) for v in value)
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return f"{value:.6f}"
    return str(value)


# A uniform's hotkey as ReShade writes it: KeyNAME=keycode,ctrl,shift,alt (not a value of the uniform)
_HOTKEY = re.compile(r"Key\w+=\s*\d+\s*,\s*\d+\s*,\s*\d+\s*,\s*\d+\s*")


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


def join_definitions(defs: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in defs.items())


def new_preset(path: str | Path) -> Preset:
    return Preset(str(path))


def read_preset(path: str | Path) -> Preset:
    path = Path(path)
    if not path.is_file():
        raise PresetError(f"{path}: preset file not found")
    if path.stat().st_size > MAX_PRESET_BYTES:
        raise PresetError(f"{path}: larger than 1 MiB, not a preset")
    try:
        raw = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as e:
        raise PresetError(f"{path}: not UTF-8 text ({e})") from None
    preset = Preset(str(path), newline="\r\n" if "\r\n" in raw else "\n", bom=raw.startswith("\ufeff"))
    text = raw[1:] if preset.bom else raw
    body = re.split(r"\r?\n", text)  # mixed line ends (an editor's LF in a CRLF file) are still lines
    preset.final_newline = body[-1] == ""
    if preset.final_newline:
        body.pop()
    table, section = preset.root, None
    for n, line in enumerate(body, 1):
        s = line.strip()
        key = None
        if s and not s.startswith(("#", ";", "//")):
            if s.startswith("["):
                if not s.endswith("]") or len(s) < 3:
                    raise PresetError(f"{path}:{n}: malformed section header {s!r}")
                section = s[1:-1].strip()
                table = preset.sections.setdefault(section, {})
            else:
                k, eq, value = s.partition("=")
                if not eq or not k.strip():
                    raise PresetError(f"{path}:{n}: expected key=value, found {s!r}")
                key = k.strip()
                table[key] = (value.strip(), n)
        preset.lines.append((section, key, line))
    return preset
