#!/usr/bin/env python3
"""The module graph of the library: its cycles and its layers.

Reads the library's sources (src/lib.rs and the modules it declares,
following `mod NAME;` to its file), finds every reference of a module to
another (`use crate::...`, `use super::...`, paths such as `crate::x::y`,
`super::y` or `child::y` in code, and names brought in by a `use`), and
resolves each to the module that defines the item. Re-exports (`pub use`)
are followed to their source where they are a facade: at the crate root,
and from a module to its own submodules; a path through any other
re-export depends on the module that re-exports. Comments and string
literals are ignored.

Nodes are the top-level modules of src/ and their direct submodules
(`pass::receptance`); deeper modules and inline modules count as the
submodule that holds them. Two graphs are checked:

* the top-level graph (a module's submodules folded into it);
* the submodule graph, where a module and its own parent are not compared
  (a `mod.rs` re-exporting its children and the children using its types
  are one module seen from outside).

Prints the cycles of both (each with the references that make it) and the
layer order of the top-level modules: layer 0 imports no other module,
layer k imports only layers below k. Code under `#[cfg(test)]` is left out
(unit tests may use any layer); `--tests` counts it too.

Exit status: 0 when both graphs are acyclic, 1 when either has a cycle,
2 when the sources cannot be read.

Usage: python3 scripts/module-graph.py [--root DIR] [--tests] [--edges]
"""

import argparse
import os
import re
import sys

IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
KEYWORDS = {"crate", "super", "self", "Self"}


def strip(text):
    """The text with comments and string/char literals blanked (newlines kept)."""
    out = []
    i, n = 0, len(text)

    def blank(s):
        return "".join("\n" if c == "\n" else " " for c in s)

    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            depth, j = 1, i + 2
            while j < n and depth:
                if text.startswith("/*", j):
                    depth, j = depth + 1, j + 2
                elif text.startswith("*/", j):
                    depth, j = depth - 1, j + 2
                else:
                    j += 1
            out.append(blank(text[i:j]))
            i = j
        elif c == "r" and re.match(r'r#*"', text[i:]) and not _ident_before(text, i):
            m = re.match(r'r(#*)"', text[i:])
            close = '"' + m.group(1)
            j = text.find(close, i + len(m.group(0)))
            j = n if j < 0 else j + len(close)
            out.append(blank(text[i:j]))
            i = j
        elif c == '"':
            j = i + 1
            while j < n and text[j] != '"':
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(blank(text[i:j]))
            i = j
        elif c == "'":
            j = _char_literal_end(text, i)
            out.append(blank(text[i:j]) if j > i + 1 else c)
            i = j if j > i + 1 else i + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def _ident_before(text, i):
    return i > 0 and (text[i - 1].isalnum() or text[i - 1] == "_")


def _char_literal_end(text, i):
    """The end of a char literal at i, or i + 1 when it is a lifetime."""
    if text.startswith("\\", i + 1):
        j = text.find("'", i + 3)
        return i + 1 if j < 0 else j + 1
    if i + 2 < len(text) and text[i + 2] == "'":
        return i + 3
    return i + 1


def matching_brace(text, i):
    """The index just past the brace that closes the one at i."""
    depth = 0
    for j in range(i, len(text)):
        if text[j] == "{":
            depth += 1
        elif text[j] == "}":
            depth -= 1
            if depth == 0:
                return j + 1
    return len(text)


class Module:
    """One file of the library: its path, text and what it declares."""

    def __init__(self, path, file, text, test):
        self.path = path  # e.g. ("pass", "receptance")
        self.file = file
        self.text = text  # stripped
        self.test = test  # the whole file is under #[cfg(test)]
        self.children = {}  # name -> child path (file modules)
        self.inline = []  # (start, end, name, test): inline `mod NAME { }`
        self.tests = []  # (start, end): test-only ranges
        self.uses = []  # (offset, scope, path, name, glob, end)


def load(root):
    """Every file module reachable from lib.rs, keyed by its path."""
    modules = {}

    def visit(path, file, test):
        with open(file, encoding="utf-8") as f:
            text = strip(f.read())
        m = Module(path, file, text, test)
        modules[path] = m
        scan_mods(m)
        base = os.path.dirname(file)
        if not (file.endswith("mod.rs") or path == ()):
            base = os.path.join(base, os.path.basename(file)[:-3])
        for name, child_test in m.declared:
            for cand in (f"{name}.rs", os.path.join(name, "mod.rs")):
                child = os.path.join(base, cand)
                if os.path.exists(child):
                    m.children[name] = path + (name,)
                    visit(path + (name,), child, test or child_test)
                    break

    visit((), os.path.join(root, "lib.rs"), False)
    return modules


ATTR_TEST = re.compile(r"#\[cfg\((?:test|all\(test\b[^\]]*|any\(test\b[^\]]*)\)\]")


def scan_mods(m):
    """Declared child files, inline modules and test-only ranges of a file."""
    text = m.text
    m.declared = []
    for a in ATTR_TEST.finditer(text):
        start = a.end()
        brace = text.find("{", start)
        semi = text.find(";", start)
        if brace >= 0 and (semi < 0 or brace < semi):
            m.tests.append((a.start(), matching_brace(text, brace)))
        else:
            m.tests.append((a.start(), semi + 1 if semi >= 0 else len(text)))
    pat = re.compile(r"\bmod\s+(" + IDENT + r")\s*([;{])")
    for d in pat.finditer(text):
        test = in_ranges(m.tests, d.start())
        if d.group(2) == ";":
            m.declared.append((d.group(1), test))
        else:
            end = matching_brace(text, d.end() - 1)
            m.inline.append((d.start(), end, d.group(1), test))


def in_ranges(ranges, pos):
    return any(a <= pos < b for a, b in ranges)


def scope_at(m, pos):
    """The module path (file path + inline modules) at an offset."""
    scope = list(m.path)
    for start, end, name, _ in sorted(m.inline):
        if start <= pos < end:
            scope.append(name)
    return tuple(scope)


USE = re.compile(
    r"(?:(?<=[;{}\]])|^)\s*(?:#\[[^\]]*\]\s*)*(?:pub(?:\s*\([^)]*\))?\s+)?use\s+", re.M
)
TOKEN = re.compile(r"::|" + IDENT + r"|[{},*;]")


def parse_uses(m):
    """Every `use` statement of a file as (offset, scope, path, name, glob)."""
    for u in USE.finditer(m.text):
        end = m.text.find(";", u.end())
        if end < 0:
            continue
        tokens = TOKEN.findall(m.text[u.end() : end])
        if tokens[:1] == ["::"]:
            continue  # an extern-crate path
        pos = [0]
        scope = scope_at(m, u.start())
        for path, name, glob in use_tree(tokens, pos, ()):
            m.uses.append((u.start(), scope, path, name, glob, end))


def use_tree(tokens, pos, prefix):
    """The leaves of a use tree: (path, the name it binds, whether a glob)."""
    path = list(prefix)
    while pos[0] < len(tokens):
        t = tokens[pos[0]]
        pos[0] += 1
        if t == "{":
            leaves = []
            while pos[0] < len(tokens) and tokens[pos[0]] != "}":
                leaves += use_tree(tokens, pos, tuple(path))
                if pos[0] < len(tokens) and tokens[pos[0]] == ",":
                    pos[0] += 1
            pos[0] += 1
            return leaves
        if t == "*":
            return [(tuple(path), None, True)]
        if t == "::":
            continue
        if t in ("}", ","):
            pos[0] -= 1
            break
        if t == "as":
            alias = tokens[pos[0]]
            pos[0] += 1
            return [(tuple(path), alias, False)]
        if t == "self" and path and len(path) == len(prefix):
            continue  # `{self, ...}`: the module itself
        path.append(t)
    return [(tuple(path), path[-1] if path else None, False)]


class Resolver:
    """Resolves a path, as written in a scope, to the module defining it."""

    def __init__(self, modules):
        self.modules = modules
        self.inline = set()
        for m in modules.values():
            for _, _, name, _ in m.inline:
                self.inline.add(m.path + (name,))
        self.imports = {}  # scope -> {name: absolute path}
        self.globs = {}  # scope -> [absolute module path]
        self.defined = {}  # file module path -> set of item names
        item = re.compile(
            r"\b(?:fn|struct|enum|trait|type|const|static|union|macro_rules!)\s+(" + IDENT + ")"
        )
        for m in modules.values():
            self.defined[m.path] = set(item.findall(m.text))
        for m in modules.values():
            for _, scope, path, name, glob, _ in m.uses:
                absolute = self.absolute(scope, path)
                if absolute is None:
                    continue
                if glob:
                    self.globs.setdefault(scope, []).append(absolute)
                elif name and name != "self":
                    self.imports.setdefault(scope, {})[name] = absolute

    def is_module(self, path):
        return path in self.modules or path in self.inline

    def absolute(self, scope, path):
        """The path from the crate root, or None for another crate."""
        if not path:
            return None
        head, rest = path[0], list(path[1:])
        if head == "crate":
            return tuple(rest)
        if head in ("self", "super"):
            base = list(scope)
            segs = list(path)
            while segs and segs[0] in ("self", "super"):
                if segs.pop(0) == "super":
                    base = base[:-1]
            return tuple(base + segs)
        if self.is_module(tuple(scope) + (head,)):
            return tuple(scope) + tuple(path)
        target = self.imports.get(tuple(scope), {}).get(head)
        if target is not None and target != tuple(path):
            return target + tuple(rest)
        for g in self.globs.get(tuple(scope), []):
            if self.is_module(g + (head,)):
                return g + tuple(path)
        return None

    def define_site(self, path, depth=0):
        """The file module that defines the item a path names."""
        here = ()
        for i, seg in enumerate(path):
            if self.is_module(here + (seg,)):
                here = here + (seg,)
                continue
            if depth < 16:
                target = self.imports.get(here, {}).get(seg)
                if target is not None and target != here + (seg,):
                    if not facade(here, target):
                        break
                    return self.define_site(target + tuple(path[i + 1 :]), depth + 1)
                for g in self.globs.get(here, []):
                    if seg in self.defined.get(g, ()) or seg in self.imports.get(g, {}):
                        if not facade(here, g):
                            break
                        return self.define_site(g + tuple(path[i:]), depth + 1)
            break
        while here and here not in self.modules:
            here = here[:-1]  # an inline module counts as its file
        return here


def facade(here, target):
    """Whether a re-export is followed to its source: from the crate root,
    or from a module to its own submodules. A path through any other
    re-export depends on the module that re-exports (its path must exist
    there), so it ends there."""
    return here == () or target[: len(here)] == here


def node(path):
    return "::".join(path[:2]) if path else "crate"


CODE_PATH = re.compile(r"(?<![:\w])(" + IDENT + r")((?:\s*::\s*" + IDENT + r")+)")


def references(m, resolver, tests):
    """Every (target file module, offset) a file refers to."""
    masked = m.text
    for offset, scope, path, name, glob, end in m.uses:
        if not tests and (m.test or in_ranges(m.tests, offset)):
            continue
        absolute = resolver.absolute(scope, path)
        if absolute is not None:
            yield resolver.define_site(absolute), offset
    spans = sorted({(o, e) for o, _, _, _, _, e in m.uses})
    pieces, last = [], 0
    for o, e in spans:
        pieces.append(masked[last:o])
        pieces.append(" " * (e - o))
        last = e
    pieces.append(masked[last:])
    masked = "".join(pieces)
    for p in CODE_PATH.finditer(masked):
        if not tests and (m.test or in_ranges(m.tests, p.start())):
            continue
        segs = [p.group(1)] + re.findall(IDENT, p.group(2))
        scope = scope_at(m, p.start())
        if segs[0] == "Self":
            continue
        absolute = resolver.absolute(scope, tuple(segs))
        if absolute is not None:
            yield resolver.define_site(absolute), p.start()


def build(modules, tests):
    """Edges between nodes: {(from, to): [file:line, ...]}."""
    for m in modules.values():
        parse_uses(m)
    resolver = Resolver(modules)
    edges = {}
    for m in modules.values():
        if m.path == ():
            continue  # the crate root re-exports; it holds no analysis
        src = node(m.path)
        for target, offset in references(m, resolver, tests):
            dst = node(target)
            if dst in (src, "crate"):
                continue
            line = m.text.count("\n", 0, offset) + 1
            edges.setdefault((src, dst), []).append(f"{m.file}:{line}")
    return edges


def sccs(nodes, adj):
    """Strongly connected components (Tarjan), each as a sorted list."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(adj.get(v, ())):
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
            out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def layers(nodes, adj):
    """Layer of each node of a DAG: 0 imports nothing, else 1 + its deepest import."""
    level = {}

    def depth(v):
        if v not in level:
            level[v] = 0
            level[v] = 1 + max((depth(w) for w in adj.get(v, ())), default=-1)
        return level[v]

    for v in nodes:
        depth(v)
    return level


def report_cycles(title, nodes, edges):
    """Print the cycles of a graph; the number of components in cycles."""
    adj = {}
    for a, b in edges:
        adj.setdefault(a, set()).add(b)
    knots = [c for c in sccs(nodes, adj) if len(c) > 1]
    print(f"{title}: {len(knots)} cycle(s)")
    for c in knots:
        print("  cycle: " + " <-> ".join(c))
        members = set(c)
        for (a, b), sites in sorted(edges.items()):
            if a in members and b in members:
                more = f" (+{len(sites) - 1} more)" if len(sites) > 1 else ""
                print(f"    {a} -> {b}: {sites[0]}{more}")
    return len(knots), adj


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--root", default=None, help="the library's src/ (default: ../src)")
    ap.add_argument("--tests", action="store_true", help="count #[cfg(test)] code too")
    ap.add_argument("--edges", action="store_true", help="print every module's imports")
    args = ap.parse_args()
    root = args.root or os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src")
    root = os.path.relpath(root)
    try:
        modules = load(root)
    except OSError as e:
        print(f"module-graph: cannot read the sources: {e}", file=sys.stderr)
        return 2
    sub_edges = build(modules, args.tests)
    sub_nodes = {node(p) for p in modules if p}
    top_nodes = {n.split("::")[0] for n in sub_nodes}
    top_edges = {}
    for (a, b), sites in sub_edges.items():
        ta, tb = a.split("::")[0], b.split("::")[0]
        if ta != tb:
            top_edges.setdefault((ta, tb), []).extend(sites)
    family = {
        (a, b): s
        for (a, b), s in sub_edges.items()
        if a.split("::")[0] != b.split("::")[0] or ("::" in a and "::" in b)
    }
    what = "with" if args.tests else "without"
    print(f"{len(top_nodes)} top-level modules, {len(sub_nodes)} modules ({what} test code)")
    n_top, top_adj = report_cycles("top-level modules", top_nodes, top_edges)
    n_sub, _ = report_cycles("submodules (a module and its parent not compared)", sub_nodes, family)
    if n_top == 0:
        level = layers(top_nodes, top_adj)
        print("layers (bottom first; each imports only layers below it):")
        for k in range(max(level.values()) + 1):
            names = sorted(v for v in level if level[v] == k)
            print(f"  {k:2}: " + ", ".join(names))
    if args.edges:
        print("imports:")
        for a in sorted(sub_nodes):
            deps = sorted(b for (x, b) in sub_edges if x == a)
            print(f"  {a} -> " + (", ".join(deps) if deps else "(none)"))
    return 1 if n_top or n_sub else 0


if __name__ == "__main__":
    try:
        sys.exit(main())
    except BrokenPipeError:  # the reader stopped (`| head`)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        sys.exit(1)
