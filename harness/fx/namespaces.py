"""FX namespaces, flattened before parsing.

ReShade's FX language has C++-style namespaces (`namespace ReShade { texture BackBufferTex : COLOR; ... }`,
used as `ReShade::BackBuffer`), and nearly every community effect meets one through ReShade.fxh. glslang's
HLSL front end parses `namespace` but does not resolve a member named without its qualifier inside its own
namespace ("unknown variable"), so the harness renames instead: every name declared at a namespace's top level
becomes `Outer__Inner__name`, at its declaration, at every unqualified use inside that namespace (and the
namespaces nested in it) and at every qualified use `Outer::Inner::name` anywhere; `::name` is the global
name. The `namespace N {` and its closing brace are blanked. Each line keeps its number, so messages still
cite the original file and line.

Limits (stated, not silent): a local variable or parameter named like a member of the enclosing namespace is
renamed with it (harmless: consistently); names declared with several declarators (`float a, b;`) record the
first only.
"""
from __future__ import annotations

from ..errors import FxError
from .parse import _apply, tokenize
from .preprocess import Preprocessed

SEP = "__"


def flatten(pre: Preprocessed) -> Preprocessed:
    toks = tokenize(pre)
    if not any(t.kind == "id" and t.text == "namespace" for t in toks):
        return pre
    blocks = _blocks(pre, toks)             # namespace path -> list of (open index, close index)
    declared = _declared(toks, blocks)      # namespace path -> names declared at its top level
    edits: list[tuple[int, int, str]] = []
    blanked: set[int] = set()               # the tokens of `namespace N {` and its `}`: never renamed
    for opens in blocks.values():
        for kw, brace, close in opens:
            edits.append((toks[kw].start, toks[brace].end, ""))
            edits.append((toks[close].start, toks[close].end, ""))
            blanked.update(range(kw, brace + 1))
            blanked.add(close)
    enclosing = _enclosing(toks, blocks)    # token index -> innermost namespace path (tuple)
    i = 0
    while i < len(toks):
        t = toks[i]
        if t.kind != "id" or i in blanked:
            i += 1
            continue
        prev = toks[i - 1].text if i else ""
        # Qualified: a :: b :: c, or ::c
        if i + 1 < len(toks) and toks[i + 1].text == "::" and prev not in (".", "::"):
            parts, j = [t.text], i
            while j + 2 < len(toks) and toks[j + 1].text == "::" and toks[j + 2].kind == "id":
                parts.append(toks[j + 2].text)
                j += 2
            path, name = tuple(parts[:-1]), parts[-1]
            full = _resolve_qualified(path, enclosing.get(i, ()), declared)
            if full is None:
                raise FxError(f"'{'::'.join(parts)}': no namespace {'::'.join(path)} declares {name}",
                              pre.where(t.line))
            edits.append((t.start, toks[j].end, SEP.join((*full, name))))
            i = j + 1
            continue
        if prev == "::" and (i < 2 or toks[i - 2].kind != "id"):  # ::name, the global one
            edits.append((toks[i - 1].start, toks[i - 1].end, ""))
            i += 1
            continue
        if prev not in (".", "::"):
            scope = enclosing.get(i, ())
            for k in range(len(scope), 0, -1):
                if t.text in declared.get(scope[:k], set()):
                    edits.append((t.start, t.end, SEP.join((*scope[:k], t.text))))
                    break
        i += 1
    return Preprocessed(_apply(pre.text, edits), pre.lines, pre.definitions)


def _resolve_qualified(path, scope, declared):
    """`path::name` seen inside `scope`: relative to the enclosing namespaces first (C++'s lookup), then
    from the global one."""
    for k in range(len(scope), -1, -1):
        full = (*scope[:k], *path)
        if full in declared:
            return full
    return None


def _blocks(pre, toks) -> dict[tuple, list]:
    out: dict[tuple, list] = {}
    stack: list[tuple[str, int, int]] = []  # (name, index of `namespace`, index of `{`)
    depth_at: list[int] = []
    depth = 0
    i = 0
    while i < len(toks):
        t = toks[i]
        if t.kind == "id" and t.text == "namespace":
            names, j = [], i + 1
            while j < len(toks) and toks[j].kind == "id":
                names.append(toks[j].text)
                if j + 1 < len(toks) and toks[j + 1].text == "::":
                    j += 2
                else:
                    j += 1
                    break
            if not names or j >= len(toks) or toks[j].text != "{":
                raise FxError("expected 'namespace NAME {'", pre.where(t.line))
            if depth != (depth_at[-1] + 1 if depth_at else 0):
                raise FxError("a namespace inside a function or declaration", pre.where(t.line))
            for n in names:  # namespace A::B { is A { B {
                stack.append((n, i, j))
            depth_at.append(depth)
            depth += 1
            i = j + 1
            continue
        if t.text == "{":
            depth += 1
        elif t.text == "}":
            depth -= 1
            if depth_at and depth == depth_at[-1]:
                depth_at.pop()
                opened = stack[-1]
                path = tuple(s[0] for s in stack)
                # `namespace A::B {` opens A and B at once: its span is B's; A is a path without one
                out.setdefault(path, []).append((opened[1], opened[2], i))
                while stack and stack[-1][1] == opened[1]:
                    out.setdefault(tuple(s[0] for s in stack), [])
                    stack.pop()
        i += 1
    if stack:
        raise FxError(f"namespace {stack[-1][0]} is not closed", pre.where(toks[stack[-1][1]].line))
    return out


def _enclosing(toks, blocks) -> dict[int, tuple]:
    spans = sorted(((o[1], o[2], path) for path, opens in blocks.items() for o in opens), key=lambda s: s[0])
    out: dict[int, tuple] = {}
    for start, end, path in spans:  # outer first: inner spans overwrite
        for k in range(start + 1, end):
            if len(path) >= len(out.get(k, ())):
                out[k] = path
    return out


def _declared(toks, blocks) -> dict[tuple, set]:
    """Names declared at each namespace's top level: the last identifier before the first (, =, ;, :, <, [,
    { or , of each statement there."""
    out: dict[tuple, set] = {}
    for path, opens in blocks.items():
        names = out.setdefault(path, set())
        inner = [(o[0], o[2]) for p, os_ in blocks.items() if len(p) > len(path) and p[:len(path)] == path
                 for o in os_]
        for _, brace, close in opens:
            i, last_id = brace + 1, None
            while i < close:
                span = next(((a, b) for a, b in inner if a <= i <= b), None)
                if span:  # a nested namespace declares into its own path
                    i, last_id = span[1] + 1, None
                    continue
                t = toks[i]
                if t.kind == "id" and t.text not in ("static", "const", "uniform", "inline", "struct"):
                    last_id = t.text
                elif t.text in ("(", "=", ";", ":", "<", "[", "{", ",") and last_id:
                    names.add(last_id)
                    if t.text != ";":
                        i = _statement_end(toks, i, close)
                    last_id = None
                i += 1
    return out


def _statement_end(toks, i: int, close: int) -> int:
    """From the token after a declared name, the index of the `;` (or a function body's `}`) that ends the
    declaration. An annotation block `< ... >` right after the name may hold `;`."""
    depth, angle = 0, toks[i].text == "<"
    j = i + (1 if angle else 0)
    while j < close:
        x = toks[j].text
        if angle:
            if x == ">" and depth == 0:
                angle = False
            elif x in ("(", "[", "{"):
                depth += 1
            elif x in (")", "]", "}"):
                depth -= 1
        elif x in ("(", "[", "{"):
            depth += 1
        elif x in (")", "]", "}"):
            depth -= 1
            if depth == 0 and x == "}" and (j + 1 >= close or toks[j + 1].text != ";"):
                return j  # a function body's closing brace ends the declaration
        elif x == ";" and depth == 0:
            return j
        j += 1
    return j
