#!/usr/bin/env python3
"""Import cycles between the modules of each crate (issue 17; docs/src/design.md).

For every crate of the workspace, reads the module tree from the file layout (`lib.rs`/`main.rs`,
`a.rs` or `a/mod.rs`, `#[path]` is not used in aerolink) and every path a module names:
`crate::a::b`, `super::x`, `self::x` (in `use` items and in expressions). A reference from
module A to module B that is neither A's ancestor nor its descendant is an edge between the two
sibling branches under their lowest common ancestor (`crate::x::y` used in `crate::z` is an
edge z -> x). A parent re-exporting its children (`pub use`) and a child naming its parent's
items are the layering the design asks for, not cycles. Prints every cycle between siblings
and exits 1 if there is one.

Usage: scripts/module-cycles.py [CRATE_SRC_DIR ...]   (default: every crate of the workspace)
"""

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_SOURCES = [ROOT / "src"] + sorted(p / "src" for p in (ROOT / "crates").iterdir() if (p / "src").is_dir())
DEFAULT_SOURCES += [p / "src" for p in sorted((ROOT / "firmware").glob("*")) if (p / "src").is_dir()]

PATH_RE = re.compile(r"\b(crate|super|self)((?:::[A-Za-z_][A-Za-z0-9_]*)+)")
USE_GROUP_RE = re.compile(r"\buse\s+(crate|super|self)::\{([^;]*)\};", re.S)
COMMENT_RE = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
STRING_RE = re.compile(r'"(?:\\.|[^"\\])*"')


def module_of(src: Path, file: Path):
    """The module path (tuple of names) of a source file, relative to the crate root."""
    rel = file.relative_to(src).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return tuple(parts)


def strip(text: str) -> str:
    return STRING_RE.sub('""', COMMENT_RE.sub("", text))


def resolve(module, head, tail, modules):
    """The longest existing module a path `head::tail` names, seen from `module`."""
    if head == "crate":
        base = ()
    elif head == "self":
        base = module
    else:
        base = module
        while tail and tail[0] == "super":
            tail = tail[1:]
            base = base[:-1]
        base = base[:-1]
    names = [t for t in tail]
    while names and names[0] == "super":
        names = names[1:]
        base = base[:-1]
    best = base
    path = base
    for name in names:
        path = path + (name,)
        if path in modules:
            best = path
        else:
            break
    return best


def references(module, text, modules):
    text = strip(text)
    found = set()
    for m in PATH_RE.finditer(text):
        tail = tuple(m.group(2).split("::")[1:])
        found.add(resolve(module, m.group(1), tail, modules))
    for m in USE_GROUP_RE.finditer(text):
        for item in m.group(2).split(","):
            first = item.strip().split("::")[0].strip()
            if first and first not in ("self", "*") and re.fullmatch(r"[A-Za-z_]\w*", first):
                found.add(resolve(module, m.group(1), (first,), modules))
    return found


def is_prefix(a, b):
    return len(a) <= len(b) and b[: len(a)] == a


def cycles_in(src: Path):
    files = sorted(src.rglob("*.rs"))
    modules = {module_of(src, f): f for f in files}
    edges = {}
    for module, file in modules.items():
        for target in references(module, file.read_text(encoding="utf-8"), modules):
            if is_prefix(module, target) or is_prefix(target, module):
                continue
            common = 0
            while module[common] == target[common]:
                common += 1
            a, b = module[: common + 1], target[: common + 1]
            edges.setdefault(a, {}).setdefault(b, set()).add((module, target))
    found = []
    # Cycles among the siblings of each parent: strongly connected components (Tarjan).
    index, low, stack, on_stack, counter = {}, {}, [], set(), [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in edges.get(v, {}):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in list(edges):
        if v not in index:
            visit(v)
    return found, edges


def name(src: Path, module) -> str:
    crate = src.parent.name if src != ROOT / "src" else "aerolink"
    return "::".join((crate,) + module)


def main(argv):
    sources = [Path(a).resolve() for a in argv] or DEFAULT_SOURCES
    failed = False
    for src in sources:
        found, edges = cycles_in(src)
        for component in found:
            failed = True
            print(f"module-cycles: import cycle in {src.relative_to(ROOT)}: "
                  + " <-> ".join(name(src, m) for m in component), file=sys.stderr)
            for a in component:
                for b, why in sorted(edges.get(a, {}).items()):
                    if b in component:
                        module, target = sorted(why)[0]
                        print(f"    {name(src, a)} -> {name(src, b)} "
                              f"(e.g. {name(src, module)} names {name(src, target)})", file=sys.stderr)
    if failed:
        return 1
    print(f"no import cycles between modules in {len(sources)} crates")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
