"""Runs the C-like FX preprocessor over an effect and its includes.

glslang's preprocessor (`glslangValidator -E`) does the work, with the macros ReShade defines. It has one
trap for FX files: it mangles escapes inside string literals (`"A\\0B\\0"`, the separator of ReShade's
`ui_items`, comes out as `"A"`). So the effect's folder is staged into a temporary copy in which every
backslash inside a string literal is replaced by a marker, and `parse.py` turns the markers back.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import FxError

BACKSLASH_MARK = "@@BS@@"
QUOTE_MARK = "@@QT@@"  # an escaped quote inside a string literal, hidden from the C preprocessor too
_STRING = re.compile(r'"(?:[^"\\\n]|\\.)*"')
_LINE = re.compile(r'^#line\s+(\d+)(?:\s+"([^"]*)")?\s*$')
_SOURCE_SUFFIXES = {".fx", ".fxh", ".fxsub", ".h", ".hlsl", ".hlsli"}
MAX_SOURCE_BYTES = 8 << 20  # an effect tree larger than this is not an effect


@dataclass
class Preprocessed:
    """Expanded text plus, for each of its lines, where it came from."""
    text: str
    lines: list[tuple[str, int]]  # per output line (0-based index): (original file, 1-based line)
    definitions: dict = field(default_factory=dict)  # the macros it was expanded with

    def where(self, index: int) -> str:
        if 0 <= index < len(self.lines):
            f, n = self.lines[index]
            return f"{f}:{n}"
        return "<generated>"


def reshade_macros(width: int, height: int, color_bit_depth: int | None = 8) -> dict[str, str]:
    """The macros ReShade defines for every effect (ReShade 6 on Vulkan). With `color_bit_depth=None`
    BUFFER_COLOR_BIT_DEPTH stays undefined, as in vkBasalt's 2020 compiler (see shaders/SSILVB/Host.fxh)."""
    m = {
        "__RESHADE__": "60000",
        "__RESHADE_PERFORMANCE_MODE__": "0",
        "__RENDERER__": "0x20000",  # Vulkan 1.0+: what ReShade reports on Vulkan
        "__VENDOR__": "0x10005",    # Mesa
        "__DEVICE__": "0",
        "__APPLICATION__": "0",
        "BUFFER_WIDTH": str(width),
        "BUFFER_HEIGHT": str(height),
        "BUFFER_RCP_WIDTH": repr(1.0 / width),
        "BUFFER_RCP_HEIGHT": repr(1.0 / height),
        "BUFFER_COLOR_SPACE": "1",
    }
    if color_bit_depth is not None:
        m["BUFFER_COLOR_BIT_DEPTH"] = str(color_bit_depth)
    return m


_MACRO_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_MACRO_VALUE = re.compile(r'^[A-Za-z0-9_.+\-*/() ]*$')


def check_definitions(defs: dict[str, str], origin: str) -> None:
    """Definitions reach a command line: allow only plain identifiers and simple values."""
    for k, v in defs.items():
        if not _MACRO_NAME.match(k):
            raise FxError(f"invalid preprocessor definition name {k!r}", origin)
        if not _MACRO_VALUE.match(str(v)):
            raise FxError(f"invalid value {v!r} for preprocessor definition {k}", origin)


def source_fingerprint(roots) -> tuple:
    """(path, size, modification time) of every source file `preprocess` would stage from `roots`: equal
    fingerprints mean equal sources, so a preprocessed and parsed effect can be reused."""
    out = []
    for root in roots:
        for dirpath, dirnames, filenames in os.walk(root):
            dirnames[:] = sorted(d for d in dirnames if not d.startswith("."))
            for name in sorted(filenames):
                src = Path(dirpath) / name
                if src.suffix.lower() in _SOURCE_SUFFIXES and not src.is_symlink():
                    st = src.stat()
                    out.append((str(src), st.st_size, st.st_mtime_ns))
    return tuple(out)


def _sources(root: Path, only: set | None):
    if only is not None:
        yield from sorted(only)
        return
    for dirpath, dirnames, filenames in os.walk(root):
        dirnames[:] = [d for d in dirnames if not d.startswith(".")]
        for name in filenames:
            yield Path(dirpath) / name


def _include_graph(effect: Path, roots: list[Path]) -> tuple[dict[Path, set] | None, list[Path] | None]:
    """One walk over the quoted #includes from the effect, each file read once, resolving a name against the
    including file's folder, then the roots (the effect's folder and the include folders). Returns
    - the files reached, per root: only those are staged, so that an effect inside a real ReShade Shaders/ folder
      full of other effects compiles; None where an #include names its file other than in quotes (a macro),
      and then every root is staged whole;
    - a chain of includes that leads back to a file without an include guard (it would expand forever), or
      None."""
    roots = [r.resolve() for r in roots]
    found: dict[Path, set] = {r: set() for r in roots}
    texts: dict[Path, str] = {}
    whole = False
    stack: list[Path] = []
    done: set[Path] = set()

    def text(f: Path) -> str:
        if f not in texts:
            texts[f] = f.read_text(encoding="utf-8", errors="replace")
        return texts[f]

    def visit(f: Path) -> list[Path] | None:
        nonlocal whole
        stack.append(f)
        for r in roots:  # under every root that holds it: nested roots (shaders/, shaders/reshade/) each stage it
            if f.is_relative_to(r):
                found[r].add(f)
        src = text(f)
        whole = whole or bool(re.search(r'^[ \t]*#[ \t]*include[ \t]*[^"\s]', src, re.MULTILINE))
        for name in (n.replace("\\", "/") for n in _INCLUDE.findall(src)):
            child = next(((base / name).resolve() for base in (f.parent, *roots) if (base / name).is_file()), None)
            if child is None or child in done:
                continue
            if child in stack:
                if not _GUARD.match(text(child)):
                    return [*stack[stack.index(child):], child]
                continue
            cycle = visit(child)
            if cycle:
                return cycle
        stack.pop()
        done.add(f)
        return None

    cycle = visit(effect.resolve())
    return (None if whole else found), cycle


def _stage(root: Path, dest: Path, only: set | None = None) -> None:
    """Copy the source files under `root` (or just the files `only` names) into `dest`, escaping backslashes
    inside string literals."""
    total = 0
    for src in _sources(root, only):
        if src.suffix.lower() not in _SOURCE_SUFFIXES or src.is_symlink():
            continue
        total += src.stat().st_size
        if total > MAX_SOURCE_BYTES:
            raise FxError(f"effect folder holds more than {MAX_SOURCE_BYTES >> 20} MiB of sources", str(root))
        text = src.read_bytes().decode("utf-8", errors="replace")
        if text.startswith("\ufeff"):  # a UTF-8 byte order mark, which ReShade strips
            text = text[1:]
        # `#pragma message` prints in ReShade's log; glslang's -E mangles it into invalid UTF-8. A blank
        # line keeps every line number.
        text = _PRAGMA_MESSAGE.sub("", text)
        # `#include "folder\file.fxh"` (Windows paths, which ReShade accepts): glslang wants slashes
        text = _INCLUDE_LINE.sub(lambda m: m.group(0).replace("\\", "/"), text)
        text = _pragma_once(text, str(src.relative_to(root)))
        text = _STRING.sub(lambda m: m.group(0).replace('\\"', QUOTE_MARK).replace("\\", BACKSLASH_MARK), text)
        out = dest / src.relative_to(root)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")


def _pragma_once(text: str, name: str) -> str:
    """glslang's preprocessor ignores `#pragma once` ("not implemented"): turn it into an include guard, with a
    `#line` so that every later line keeps its number."""
    lines = text.split("\n")
    for i, line in enumerate(lines):
        if _PRAGMA_ONCE.match(line):
            guard = "__SSILVB_ONCE_" + hashlib.sha1(name.encode()).hexdigest()[:12]
            lines[i] = f"#ifndef {guard}\n#define {guard}\n#line {i + 2}"
            return "\n".join(lines) + ("" if text.endswith("\n") else "\n") + "#endif\n"
    return text


_INCLUDE_LINE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"[^"\n]*"', re.MULTILINE)
_PRAGMA_ONCE = re.compile(r"^[ \t]*#[ \t]*pragma[ \t]+once\b")
_PRAGMA_MESSAGE = re.compile(r"^[ \t]*#[ \t]*pragma[ \t]+message\b.*$", re.MULTILINE)
_INCLUDE = re.compile(r'^[ \t]*#[ \t]*include[ \t]*"([^"]+)"', re.MULTILINE)
_GUARD = re.compile(r"^\s*(?:(?://[^\n]*|/\*.*?\*/)\s*)*#\s*(?:ifndef|pragma\s+once|if\s+!\s*defined)", re.DOTALL)


def glslang_path() -> str:
    exe = shutil.which("glslangValidator")
    if not exe:
        raise FxError("glslangValidator not found: install Debian's glslang-tools (make deps does)")
    return exe


def preprocess(effect: Path, definitions: dict[str, str], include_dirs: list[Path] = ()) -> Preprocessed:
    """Expand `effect` with `definitions` (macro name -> value). Errors cite the original file and line."""
    effect = Path(effect).resolve()
    if not effect.is_file():
        raise FxError("effect file not found", str(effect))
    check_definitions(definitions, str(effect))
    root = effect.parent
    with tempfile.TemporaryDirectory(prefix="ssilvb-pp-") as tmp:
        tmp = Path(tmp)
        reach, cycle = _include_graph(effect, [root, *(Path(d) for d in include_dirs)])
        if cycle:
            names = " -> ".join(p.name for p in cycle)
            raise FxError(f"#include cycle without an include guard: {names}", str(effect))
        _stage(root, tmp / "src", reach[root.resolve()] if reach else None)
        extra = []
        for i, inc in enumerate(include_dirs):
            _stage(Path(inc).resolve(), tmp / f"inc{i}", reach[Path(inc).resolve()] if reach else None)
            extra.append(tmp / f"inc{i}")
        staged = tmp / "src" / effect.name
        cmd = [glslang_path(), "-E", "-D", "-S", "frag", f"-I{staged.parent}"]
        cmd += [f"-I{d}" for d in extra]
        cmd += [f"-D{k}={v}" for k, v in definitions.items()]
        cmd.append(str(staged))
        proc = subprocess.run(cmd, capture_output=True, cwd=tmp, timeout=60)
        proc.stdout = proc.stdout.decode("utf-8", errors="replace")
        proc.stderr = proc.stderr.decode("utf-8", errors="replace")
        staged_prefix = {str(tmp / "src"): str(root)}
        staged_prefix.update({str(d): str(Path(inc).resolve()) for d, inc in zip(extra, include_dirs, strict=True)})

        def unstage(name: str) -> str:
            p = os.path.normpath(os.path.join(tmp, name) if not os.path.isabs(name) else name)
            for s, o in staged_prefix.items():
                if p == s or p.startswith(s + os.sep):
                    return _display(Path(o + p[len(s):]))
            return name

        if proc.returncode != 0:
            raise FxError(_first_error(proc.stdout + proc.stderr, unstage, str(effect)))
        out = _split_lines(proc.stdout, unstage, str(effect))
        out.definitions = dict(definitions)
        return out


def _display(p: Path) -> str:
    """Paths in messages: relative to the working directory when below it."""
    try:
        return str(p.resolve().relative_to(Path.cwd()))
    except ValueError:
        return str(p)


_GLSLANG_ERR = re.compile(r"ERROR: (.+?):(\d+): (.*)")


def _first_error(out: str, unstage, effect: str) -> str:
    for line in out.splitlines():
        m = _GLSLANG_ERR.match(line.strip())
        if m:
            msg = m.group(3).strip()
            if "preprocessor directive cannot be preceded by another token" in msg:
                msg += (" (a '#' inside a line: the stringizing operator #param of a macro, which glslang's "
                        "preprocessor, the one the harness uses, does not have)")
            return f"{unstage(m.group(1))}:{m.group(2)}: {msg}"
    return f"{_display(Path(effect))}: preprocessing failed: {out.strip()[:500]}"


def _split_lines(text: str, unstage, effect: str) -> Preprocessed:
    out_lines: list[str] = []
    where: list[tuple[str, int]] = []
    cur_file, cur_line = _display(Path(effect)), 1
    for raw in text.split("\n"):
        m = _LINE.match(raw.strip())
        if m:
            cur_line = int(m.group(1))
            if m.group(2) is not None:
                cur_file = unstage(m.group(2))
            continue
        out_lines.append(raw)
        where.append((cur_file, cur_line))
        cur_line += 1
    return Preprocessed("\n".join(out_lines), where)
