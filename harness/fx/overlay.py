"""What ReShade's overlay lists under "Preprocessor definitions" for an effect.

ReShade's preprocessor records every macro that an active `#if`, `#elif`, `#ifdef` or `#ifndef` tests while it is
not defined (`preprocessor::used_macro_definitions` in ReShade's source), and the overlay shows those except
names shorter than 8 characters, names starting with `_`, `BUFFER_` or `RESHADE_`, and names containing
`INCLUDE_`. This follows the effect's `#include`s in order with the host's macros defined, evaluates each
conditional as glslang would, and returns that list: the settings a user sees, and may set.
"""
from __future__ import annotations

import re
from pathlib import Path

_DIRECTIVE = re.compile(r"^\s*#\s*(\w+)\s*(.*?)\s*$")
_NAME = re.compile(r"\b[A-Za-z_]\w*\b")


def _hidden(name: str) -> bool:
    return (len(name) < 8 or name.startswith(("_", "BUFFER_", "RESHADE_")) or "INCLUDE_" in name)


def _value(expr: str, defined: dict[str, str]) -> bool:
    """A preprocessor condition: defined(X), integers, comparisons, && || ! and parentheses."""
    expr = re.sub(r"defined\s*\(\s*(\w+)\s*\)|defined\s+(\w+)",
                  lambda m: "1" if (m.group(1) or m.group(2)) in defined else "0", expr)
    for _ in range(8):  # macros defined as other macros
        expr = _NAME.sub(lambda m: defined.get(m.group(0), "0") if not m.group(0).isdigit() else m.group(0), expr)
    py = expr.replace("&&", " and ").replace("||", " or ").replace("!=", " __ne__ ").replace("!", " not ")
    py = py.replace(" __ne__ ", "!=")
    py = re.sub(r"\b(0x[0-9a-fA-F]+|\d+)[uUlL]*\b", r"\1", py)
    if "**" in py or not re.fullmatch(r"(\s|0x[0-9a-fA-F]+|\d+|and|or|not|[()<>=!+\-*/%])*", py):
        return True  # something this reader does not evaluate: count the branch as taken
    try:
        return bool(eval(py, {"__builtins__": {}}, {}))  # only digits and operators are left
    except Exception:  # noqa: BLE001 - an expression this reader cannot evaluate counts as true
        return True


def listed_definitions(effect: str | Path, include_dirs: list[Path], host: dict[str, str]) -> list[str]:
    """The macros ReShade's overlay would list for `effect` with the host's macros `host` defined."""
    defined = dict(host)
    tested: list[str] = []

    def visit(path: Path) -> None:
        stack: list[tuple[bool, bool]] = []  # (this branch active, some branch of this #if was taken)
        for line in path.read_text(encoding="utf-8-sig").splitlines():
            m = _DIRECTIVE.match(line)
            if not m:
                continue
            word, rest = m.groups()
            rest = rest.split("//")[0].strip()
            outer = all(a for a, _ in stack)
            if word in ("if", "ifdef", "ifndef", "elif"):
                if word == "elif":
                    _, taken = stack.pop()
                    outer = all(a for a, _ in stack)
                    if taken:
                        stack.append((False, True))
                        continue
                if outer:
                    names = [rest] if word in ("ifdef", "ifndef") else \
                        [n for n in _NAME.findall(re.sub(r"defined", " ", rest)) if not n.isdigit()]
                    tested.extend(n for n in names if n not in defined and n not in tested)
                if word == "ifdef":
                    ok = rest in defined
                elif word == "ifndef":
                    ok = rest not in defined
                else:
                    ok = _value(rest, defined)
                stack.append((ok and outer, ok))
            elif word == "else":
                _, taken = stack.pop()
                stack.append((not taken and all(a for a, _ in stack), True))
            elif word == "endif":
                stack.pop()
            elif not outer:
                continue
            elif word == "define":
                name, _, value = rest.partition(" ")
                defined[name.split("(")[0]] = value.strip() or "1"
            elif word == "undef":
                defined.pop(rest, None)
            elif word == "include":
                target = rest.strip('"<>')
                for base in [path.parent, *include_dirs]:
                    if (base / target).is_file():
                        visit(base / target)
                        break

    visit(Path(effect))
    return [n for n in tested if not _hidden(n)]
