#!/usr/bin/env python3
"""List every Rust function longer than N lines (issue 21: at most 80).

A function's length is counted from the line of its `fn` keyword to the line
of its closing brace, both included (doc comments and attributes above it are
not counted). The Rust text is read by a small lexer that skips comments
(nested block comments too), string, raw-string, byte and char literals, so
a brace inside a string or comment is not taken for a block. Declarations
without a body (trait methods, `extern` items) are not functions here.

Usage: scripts/long-functions.py [--max N] [--tests] [ROOT]

Searches src/, fft/src/, io/src/, render/src/, cli/src/ and python/src/ under ROOT (default: the
repository holding this script); with --tests also tests/ and cli/tests/.
Prints one line per long function, `path:line: name (lines)`, longest
first, and exits 1 if there is any, 0 if none.
"""

import argparse
import os
import sys

SOURCE_DIRS = ["src", "fft/src", "io/src", "render/src", "cli/src", "python/src"]
TEST_DIRS = ["tests", "cli/tests"]


def skip_block_comment(text, i, line):
    """Skip a (nested) block comment starting at text[i] == '/', '*'."""
    depth = 0
    n = len(text)
    while i < n:
        if text.startswith("/*", i):
            depth += 1
            i += 2
        elif text.startswith("*/", i):
            depth -= 1
            i += 2
            if depth == 0:
                return i, line
        else:
            if text[i] == "\n":
                line += 1
            i += 1
    return i, line


def skip_string(text, i, line):
    """Skip a "..." literal starting at the opening quote text[i]."""
    i += 1
    n = len(text)
    while i < n:
        c = text[i]
        if c == "\\":
            if i + 1 < n and text[i + 1] == "\n":
                line += 1
            i += 2
            continue
        if c == "\n":
            line += 1
        i += 1
        if c == '"':
            break
    return i, line


def skip_raw_string(text, i, line):
    """Skip r#"..."# (text[i] is the 'r'); None when it is not one."""
    j = i + 1
    hashes = 0
    while j < len(text) and text[j] == "#":
        hashes += 1
        j += 1
    if j >= len(text) or text[j] != '"':
        return None
    end = '"' + "#" * hashes
    k = text.find(end, j + 1)
    if k < 0:
        k = len(text)
    line += text.count("\n", j, k)
    return k + len(end), line


def skip_quote(text, i):
    """Skip a char literal at text[i] == "'", or a lifetime's quote."""
    n = len(text)
    if i + 1 < n and text[i + 1] == "\\":
        k = text.find("'", i + 2)
        return (k + 1) if k >= 0 else n
    if i + 2 < n and text[i + 2] == "'":
        return i + 3
    return i + 1


def tokens(text):
    """Yield (kind, value, line): identifiers and the brackets ; { } ( ) [ ]."""
    i, line, n = 0, 1, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif text.startswith("//", i):
            k = text.find("\n", i)
            i = n if k < 0 else k
        elif text.startswith("/*", i):
            i, line = skip_block_comment(text, i, line)
        elif c == '"':
            i, line = skip_string(text, i, line)
        elif c == "'":
            i = skip_quote(text, i)
        elif c.isalpha() or c == "_":
            j = i
            while j < n and (text[j].isalnum() or text[j] == "_"):
                j += 1
            word = text[i:j]
            raw = None
            if word in ("r", "br"):
                raw = skip_raw_string(text, j - 1, line)
            if raw is not None:
                i, line = raw
            elif word == "b" and j < n and text[j] in "\"'":
                i = j
            else:
                yield ("ident", word, line)
                i = j
        elif c in "{}()[];":
            yield ("punct", c, line)
            i += 1
        else:
            i += 1


def functions(text):
    """Yield (name, first_line, last_line) of every fn with a body."""
    toks = list(tokens(text))
    for k, (kind, value, line) in enumerate(toks):
        if kind != "ident" or value != "fn":
            continue
        if k + 1 >= len(toks) or toks[k + 1][0] != "ident":
            continue  # a fn-pointer type, `fn(f64) -> f64`
        name = toks[k + 1][1]
        end = body_end(toks, k + 2)
        if end is not None:
            yield name, line, end


def body_end(toks, k):
    """The last line of the body whose `{` follows the signature at toks[k]."""
    nesting = 0
    while k < len(toks):
        kind, value, _ = toks[k]
        if kind == "punct":
            if value in "([":
                nesting += 1
            elif value in ")]":
                nesting -= 1
            elif value == ";" and nesting == 0:
                return None
            elif value == "{" and nesting == 0:
                break
        k += 1
    depth = 0
    while k < len(toks):
        kind, value, line = toks[k]
        if kind == "punct" and value == "{":
            depth += 1
        elif kind == "punct" and value == "}":
            depth -= 1
            if depth == 0:
                return line
        k += 1
    return None


def rust_files(root, dirs):
    """Every .rs file under root/dir for dir in dirs, sorted."""
    found = []
    for d in dirs:
        base = os.path.join(root, d)
        for dirpath, dirnames, filenames in os.walk(base):
            dirnames[:] = sorted(x for x in dirnames if x != "target")
            found.extend(
                os.path.join(dirpath, f) for f in filenames if f.endswith(".rs")
            )
    return sorted(found)


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--max", type=int, default=80, metavar="N",
                        help="the most lines a function may have (default 80)")
    parser.add_argument("--tests", action="store_true",
                        help="search tests/ and cli/tests/ too")
    parser.add_argument("root", nargs="?", default=os.path.dirname(here),
                        help="the repository root (default: this script's)")
    args = parser.parse_args()
    if args.max < 1:
        parser.error(f"--max {args.max}: must be at least 1")
    dirs = SOURCE_DIRS + (TEST_DIRS if args.tests else [])
    long = []
    for path in rust_files(args.root, dirs):
        with open(path, encoding="utf-8") as f:
            text = f.read()
        rel = os.path.relpath(path, args.root)
        for name, first, last in functions(text):
            lines = last - first + 1
            if lines > args.max:
                long.append((lines, rel, first, name))
    long.sort(key=lambda t: (-t[0], t[1], t[2]))
    for lines, rel, first, name in long:
        print(f"{rel}:{first}: {name} ({lines} lines)")
    sys.stdout.flush()
    if long:
        print(f"{len(long)} function(s) over {args.max} lines", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
