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


# -------------------------------------------------------------------------------------------------------------
# Where a definition belongs, and merging a preset fragment into a user's preset

# ReShade looks a definition up in the effect's preset section, then the preset's root, then ReShade.ini's
# [GENERAL] PreprocessorDefinitions (crosire/reshade: runtime::get_preprocessor_definition): the first found
# wins. The RESHADE_DEPTH_* settings describe the game's depth buffer for every effect that reads it, so they
# belong in ReShade.ini; a preset that sets them overrides the user's working global settings.
DEPTH_PREFIX = "RESHADE_DEPTH_"
RESHADE_INI_SECTION = "GENERAL"


def split_definitions(value: str, where: str = "PreprocessorDefinitions") -> dict[str, str]:
    """'A=1,B=2,C' as ReShade reads it (a name alone is 1)."""
    return _split_definitions(value, where)


def global_definitions(reshade_ini: Preset) -> dict[str, str]:
    """ReShade.ini's [GENERAL] PreprocessorDefinitions: the global definitions every effect sees."""
    table = reshade_ini.sections.get(RESHADE_INI_SECTION, {})
    if "PreprocessorDefinitions" not in table:
        return {}
    value, line = table["PreprocessorDefinitions"]
    return _split_definitions(value, f"{reshade_ini.path}:{line}")


def effective_definitions(effect_file: str, reshade_ini: Preset | None, preset: Preset | None,
                          sources: dict | None = None) -> dict[str, str]:
    """What ReShade compiles `effect_file` with, from these files: global < preset root < effect section.
    `sources` receives 'file:line' for each name."""
    out: dict[str, str] = {}
    layers = []
    if reshade_ini is not None:
        layers.append((reshade_ini, reshade_ini.sections.get(RESHADE_INI_SECTION, {})))
    if preset is not None:
        layers += [(preset, preset.root), (preset, preset.sections.get(effect_file, {}))]
    for p, table in layers:
        if "PreprocessorDefinitions" in table:
            value, line = table["PreprocessorDefinitions"]
            defs = _split_definitions(value, f"{p.path}:{line}")
            out.update(defs)
            if sources is not None:
                sources.update(dict.fromkeys(defs, f"{p.path}:{line}"))
    return out


def update_definitions(p: Preset, section: str | None, defs: dict[str, str]) -> bool:
    """Set `defs` in a PreprocessorDefinitions line, keeping its other entries and their order; whether the
    line changed."""
    table = p.root if section is None else p.sections.get(section, {})
    have = _split_definitions(table["PreprocessorDefinitions"][0], p.path) if "PreprocessorDefinitions" in table else {}
    merged = {**have, **{k: str(v) for k, v in defs.items()}}
    if merged != have or "PreprocessorDefinitions" not in table:
        p.set(section, "PreprocessorDefinitions", join_definitions(merged))
        return True
    return False


@dataclass
class MergeReport:
    changes: list = field(default_factory=list)       # what was set, in words
    depth: dict = field(default_factory=dict)         # RESHADE_DEPTH_* the fragment holds: ReShade.ini's


def merge_fragment(user: Preset, fragment: Preset, effect_file: str = "SSILVB.fx",
                   position: str = "first") -> MergeReport:
    """Merge `fragment`'s settings for `effect_file` into `user` (a preset with other effects): its uniforms
    into the effect's section, its non-depth definitions where the fragment had them, its technique into
    Techniques and TechniqueSorting (`position` "first": before the user's effects, so indirect light is
    added before their grading and sharpening, or "last"). Every other line of `user` stays as it was. The
    fragment's RESHADE_DEPTH_* definitions are not written: they are returned for ReShade.ini."""
    if position not in ("first", "last"):
        raise PresetError(f"position must be first or last, not {position!r}")
    report = MergeReport()
    for section in (None, effect_file):
        table = fragment.root if section is None else fragment.sections.get(effect_file, {})
        if "PreprocessorDefinitions" not in table:
            continue
        value, line = table["PreprocessorDefinitions"]
        defs = _split_definitions(value, f"{fragment.path}:{line}")
        report.depth.update({k: v for k, v in defs.items() if k.startswith(DEPTH_PREFIX)})
        rest = {k: v for k, v in defs.items() if not k.startswith(DEPTH_PREFIX)}
        if rest and update_definitions(user, section, rest):
            where = "the preset's root" if section is None else f"[{effect_file}]"
            report.changes.append(f"definitions {join_definitions(rest)} in {where}")
    for key, (value, _) in fragment.sections.get(effect_file, {}).items():
        if key == "PreprocessorDefinitions" or _HOTKEY.fullmatch(f"{key}={value}"):
            continue
        old = user.sections.get(effect_file, {}).get(key, (None,))[0]
        if old != value:
            user.set(effect_file, key, value)
            report.changes.append(f"[{effect_file}] {key}={value}" + (f" (was {old})" if old is not None else ""))
    ours = [t for t in fragment.root.get("Techniques", ("", 0))[0].split(",") if t.endswith(f"@{effect_file}")]
    if not ours:
        ours = [f"{Path(effect_file).stem}@{effect_file}"]
    for key in ("Techniques", "TechniqueSorting"):
        if key not in user.root and key == "TechniqueSorting":
            continue  # ReShade sorts by Techniques where the user's file has no sorting of its own
        have = [t for t in user.root.get(key, ("", 0))[0].split(",") if t]
        add = [t for t in ours if t not in have]
        if add:
            user.set(None, key, ",".join([*add, *have] if position == "first" else [*have, *add]))
            report.changes.append(f"{key}: {', '.join(add)} added {'before' if position == 'first' else 'after'} "
                                  f"the {len(have)} already there")
    return report


def depth_advice(needed: dict[str, str], reshade_ini: Preset | None, preset: Preset | None,
                 effect_file: str = "SSILVB.fx") -> list[tuple[str, str, str, str, str]]:
    """Per depth setting the game needs: (name, needed, the value ReShade would compile with, where it comes
    from, verdict). A preset that sets a depth setting overrides the global one for every effect: the advice is to
    move it to ReShade.ini."""
    sources: dict = {}
    have = effective_definitions(effect_file, reshade_ini, preset, sources)
    rows = []
    for name, want in needed.items():
        got, where = have.get(name), sources.get(name, "ReShade's default")
        in_preset = preset is not None and where.startswith(f"{preset.path}:")
        if in_preset:
            verdict = ("move to ReShade.ini: the preset overrides the global setting for every effect"
                       if _same(got, want) else f"wrong, set by the preset: remove it there, set {name}={want} "
                                                  "in ReShade.ini")
        elif got is None:
            verdict = f"missing: set {name}={want} in ReShade.ini (ReShade's default applies)"
        elif _same(got, want):
            verdict = "ok"
        else:
            verdict = f"wrong: set {name}={want} in ReShade.ini"
        rows.append((name, str(want), "(unset)" if got is None else got, where, verdict))
    return rows


def _same(a, b) -> bool:
    try:
        return a is not None and float(a) == float(b)
    except ValueError:
        return str(a) == str(b)


def set_global_definitions(reshade_ini: Preset, defs: dict[str, str]) -> None:
    """Write `defs` into ReShade.ini's [GENERAL] PreprocessorDefinitions, keeping every other line."""
    update_definitions(reshade_ini, RESHADE_INI_SECTION, defs)
