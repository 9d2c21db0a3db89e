#!/usr/bin/env python3
"""Lists the C++ functions longer than a limit (default 80 lines), longest first.

A function is a brace block opened at namespace or class scope after a `)` (a definition, a
TEST body, a constructor with its initializer list); its length counts the lines from the line
of its name to its closing brace. Comments, strings and character literals are blanked first, so
braces in them do not count. Lambdas and local classes count in the function that holds them.
stdlib only.

usage: tools/long_functions.py [--limit N] [--check] [paths...]   (default path: src)
  --check: exit 1 when a function over the limit is not listed in docs/architecture.md's
           "Long functions" section (as `file:Function`)
"""
import argparse
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent


def blank_comments_and_strings(text):
    """text with comments, string and char literals replaced by spaces (newlines kept)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        elif c == 'R' and text.startswith('R"', i) and (i == 0 or not text[i - 1].isalnum()):
            m = re.match(r'R"([^(]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():  # a digit separator: 1'000
                out.append(c)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j += 1
        else:
            out.append(c)
            i += 1
            continue
        out.append("".join(ch if ch == "\n" else " " for ch in text[i:j]))
        i = j
    return "".join(out)


def functions(path):
    """(name, first line, line count) of each function defined in path."""
    text = blank_comments_and_strings(path.read_text(errors="replace"))
    found = []
    scopes = []  # per open brace: "ns" (namespace/class/extern/enum...), "fn" or "block"
    start = 0  # where the current declaration began (after the last ; { or } at scope level)
    line_of = lambda pos: text.count("\n", 0, pos) + 1
    fn_start = None
    for pos, c in enumerate(text):
        if c == "{":
            head = text[start:pos]
            in_function = "fn" in scopes
            if in_function:
                scopes.append("block")
            elif re.search(r"\)\s*(const|noexcept|override|final|mutable|->[^;{]*|\s)*$", head) or (
                    re.search(r"\)\s*:", head) and not re.search(r"\b(class|struct)\b", head)):
                scopes.append("fn")
                m = re.search(r"([A-Za-z_][\w:~<>]*)\s*\(", head)
                name = m.group(1) if m else "?"
                t = re.search(r"\b(TEST|TEST_F|TEST_P)\s*\(\s*(\w+)\s*,\s*(\w+)", head)
                if t:  # a test body: its suite and name
                    m, name = t, f"{t.group(2)}.{t.group(3)}"
                name_pos = start + (m.start(1) if m else len(head) - len(head.lstrip()))
                fn_start = (name, line_of(name_pos))
            else:
                scopes.append("ns")
            start = pos + 1
        elif c == "}":
            kind = scopes.pop() if scopes else "ns"
            if kind == "fn" and "fn" not in scopes:
                name, first = fn_start
                found.append((name, first, line_of(pos) - first + 1))
            start = pos + 1
        elif c == ";" and "fn" not in scopes:
            start = pos + 1
    return found


def documented(architecture_md):
    """`file:Function` entries of the "Long functions" section of docs/architecture.md."""
    text = architecture_md.read_text()
    m = re.search(r"^## Long functions\n(.*?)(?=^## |\Z)", text, re.M | re.S)
    return set(re.findall(r"`([\w/.]+:[\w:~.]+)`", m.group(1))) if m else set()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--limit", type=int, default=80)
    parser.add_argument("--check", action="store_true")
    parser.add_argument("paths", nargs="*", default=[str(ROOT / "src")])
    args = parser.parse_args()
    files = []
    for p in map(pathlib.Path, args.paths):
        files += sorted(p.rglob("*.cc")) + sorted(p.rglob("*.h")) if p.is_dir() else [p]
    long = []
    for f in files:
        for name, first, lines in functions(f):
            if lines > args.limit:
                rel = f.resolve().relative_to(ROOT) if f.resolve().is_relative_to(ROOT) else f
                long.append((lines, f"{rel}:{first}", f"{rel}:{name}"))
    long.sort(reverse=True)
    known = documented(ROOT / "docs" / "architecture.md") if args.check else set()
    unexplained = 0
    for lines, where, key in long:
        note = ""
        if args.check and key not in known:
            note = "  (no reason in docs/architecture.md)"
            unexplained += 1
        print(f"{lines:4d} lines  {where}  {key.split(':', 1)[1]}{note}")
    if args.check and unexplained:
        print(f"long_functions: {unexplained} function(s) over {args.limit} lines without a reason")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
