#!/usr/bin/env python3
"""imports.py [SRC]: fail on an import circle between files of the library, or on a module
that imports one downstream of it in the pipeline of DESIGN.md.

Reads `use crate::...` and `super::...` paths (also inside braces and in-line `crate::x::`
paths), resolves each to the file of the deepest module it names, and
- finds strongly connected components of the file graph (Tarjan): any with two or more
  files is a circle;
- checks that a file in top-level module A names only top-level modules at A's level or
  upstream of it (LAYERS below).
Exit 0 when clean, 1 with one line per problem otherwise."""
import os
import re
import sys

# Upstream first. Modules on one line are at the same level and may not import each other.
LAYERS = [
    ["geom", "progress", "output"],
    ["raster"],
    ["mesh"],
    ["network"],
    ["methods"],
    ["paths"],
    ["bend"],
    ["machine"],
    ["sheet", "eval"],
    ["kit"],
]
RANK = {m: i for i, layer in enumerate(LAYERS) for m in layer}


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    text = re.sub(r"//[^\n]*", "", text)
    return re.sub(r'"(\\.|[^"\\])*"', '""', text)


def module_path(root, path):
    """`src/a/b.rs` -> ['a', 'b']; `src/a/mod.rs` -> ['a']; lib.rs -> []."""
    parts = os.path.relpath(path, root)[:-3].split(os.sep)
    if parts[-1] in ("mod", "lib", "main"):
        parts = parts[:-1]
    return parts


def file_of(modules, parts):
    """The file of the deepest existing module named by `parts`."""
    for k in range(len(parts), 0, -1):
        key = tuple(parts[:k])
        if key in modules:
            return modules[key]
    return None


def paths_in(text):
    """Every `crate::...` / `super::...` path, with brace groups expanded one level."""
    out = []
    for m in re.finditer(r"\b(crate|super)((?:::(?:super|\w+))*)(::\{([^{}]*)\})?", text):
        head = [m.group(1)] + [p for p in m.group(2).split("::") if p]
        if m.group(4) is not None:
            for item in m.group(4).split(","):
                first = item.strip().split("::")[0].split(" ")[0]
                out.append(head + ([first] if first and first != "self" else []))
        else:
            out.append(head)
    return out


def resolve(here, path):
    parts = list(here)
    it = iter(path)
    first = next(it)
    rest = list(it)
    if first == "crate":
        parts = []
    else:
        parts = parts[:-1]
        while rest and rest[0] == "super":
            parts = parts[:-1]
            rest = rest[1:]
    return parts + rest


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else "src"
    files = {}
    for d, _, names in os.walk(root):
        for n in names:
            if n.endswith(".rs"):
                p = os.path.join(d, n)
                files[p] = module_path(root, p)
    files = {p: m for p, m in files.items() if not p.startswith(os.path.join(root, "cli"))
             and not p.endswith("main.rs")}
    modules = {tuple(m): p for p, m in files.items()}
    edges = {p: set() for p in files}
    problems = []
    for p, here in files.items():
        # A `mod.rs` file's own module is its folder; `super` from it is the parent.
        here_mod = here if not (p.endswith("mod.rs") or p.endswith("lib.rs")) else here + ["_"]
        text = strip_comments(open(p, encoding="utf-8").read())
        # Unit tests may reach anywhere in the crate.
        text = re.split(r"#\[cfg\(test\)\]", text)[0]
        for path in paths_in(text):
            target = resolve(here_mod, path)
            if not target:
                continue
            f = file_of(modules, target)
            if f is None or f == p:
                continue
            if here and target and here[0] in RANK and target[0] in RANK:
                a, b = RANK[here[0]], RANK[target[0]]
                if b > a or (b == a and here[0] != target[0]):
                    problems.append(f"{p}: imports {'::'.join(target)}, downstream of {here[0]}")
            # A file's own descendants are below it; only sideways or upward edges can close
            # a circle, but all edges count for the search.
            edges[p].add(f)
    index, low, stack, on, sccs, counter = {}, {}, [], set(), [], [0]
    sys.setrecursionlimit(100000)

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(sorted(comp))

    for v in sorted(files):
        if v not in index:
            visit(v)
    for c in sccs:
        problems.append("import circle: " + " ".join(c))
    for line in sorted(set(problems)):
        print(line)
    if problems:
        return 1
    print(f"imports: {len(files)} files, no circle, every module imports upstream only")
    return 0


if __name__ == "__main__":
    sys.exit(main())
