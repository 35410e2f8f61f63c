#!/usr/bin/env python3
"""List the C++ functions longer than a limit (default 150 lines) in the given folders.

Usage: scripts/function_lengths.py [--limit N] [--all] [DIR_OR_FILE ...]   (default: core/src apps)

A function is a brace block whose header (the text since the previous ';', '{' or '}') has a parameter
list and is not a control statement, a class, a namespace or an initialiser; its length counts the
lines from the header's first line to the closing brace, nested lambdas included. Comments, strings
and character literals are blanked first so that braces inside them do not count. Exit status 1 when
a function is over the limit (issue 36: no function in core/src or apps over 150 lines).
"""
import argparse
import pathlib
import re
import sys

CONTROL = re.compile(r"^\s*(?:\}\s*)?(?:else\s+)?(?:if|for|while|switch|catch|do|else|try)\b")
TYPE_DECL = re.compile(r"\b(?:namespace|class|struct|union|enum)\b[^()]*$")


def blank_literals(text):
    """Comments, string and char literals replaced by spaces, newlines kept (line numbers stay)."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif text.startswith('R"', i):
            m = re.match(r'R"([^(\s]*)\(', text[i:])
            end = text.find(")" + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(" " * (j - i))
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name, first_line, last_line) of each function definition in a C++ file."""
    text = blank_literals(path.read_text(encoding="utf-8", errors="replace"))
    text = re.sub(r"^\s*#.*$", "", text, flags=re.M)  # preprocessor lines
    found, stack = [], []  # stack: (is_function, name, first_line) per open brace
    header_start = 0
    line_of = lambda pos: text.count("\n", 0, pos) + 1
    for pos, c in enumerate(text):
        if c == ";":
            header_start = pos + 1
        elif c == "{":
            header = text[header_start:pos]
            inside_function = any(f for f, _, _ in stack)
            is_fn = False
            name = ""
            if not inside_function and ")" in header and not CONTROL.match(header) and not TYPE_DECL.search(header):
                flat = " ".join(header.split())
                m = re.search(r"([~\w:<>,\s*&]+?)\s*\((?:[^()]|\([^()]*\))*\)[^(]*$", flat)
                if m and "=" not in flat.split("(")[0]:
                    is_fn = True
                    name = m.group(1).split()[-1] if m.group(1).split() else "?"
            first = line_of(header_start + len(header) - len(header.lstrip()))
            stack.append((is_fn, name, first))
            header_start = pos + 1
        elif c == "}":
            if stack:
                is_fn, name, first = stack.pop()
                if is_fn:
                    found.append((name, first, line_of(pos)))
            header_start = pos + 1
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="*", default=["core/src", "apps"])
    ap.add_argument("--limit", type=int, default=150)
    ap.add_argument("--all", action="store_true", help="list every function, longest first")
    args = ap.parse_args()
    files = []
    for p in map(pathlib.Path, args.paths):
        files += sorted(p.rglob("*.cpp")) + sorted(p.rglob("*.hpp")) if p.is_dir() else [p]
    rows = [(last - first + 1, f"{path}:{first}", name) for path in files for name, first, last in functions(path)]
    rows.sort(reverse=True)
    over = [r for r in rows if r[0] > args.limit]
    for n, where, name in rows if args.all else over:
        print(f"{n:5d}  {where}  {name}")
    print(f"{len(rows)} functions in {len(files)} files; {len(over)} over {args.limit} lines", file=sys.stderr)
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
