#!/usr/bin/env python3
"""Lists source files and functions that are too long to read in one sitting.

A .cpp longer than MAX_FILE_LINES lines, or a function whose body (opening brace
to closing brace) is longer than MAX_FUNCTION_LINES lines, is printed as
`file:line: ...`. Lambdas and local classes count toward their enclosing
function. The parser blanks comments, string, raw-string and character
literals and preprocessor lines first, then matches braces at namespace and
class scope, so braces inside literals never confuse it.
"""

import argparse
import os
import re
import sys

MAX_FILE_LINES = 450
MAX_FUNCTION_LINES = 80
DEFAULT_DIRS = ("framework", "modules", "tools", "parts")
FUNCTION_EXTS = (".cpp", ".cc", ".cxx", ".h", ".hpp", ".hh")
FILE_EXTS = (".cpp", ".cc", ".cxx")
SKIP_DIRS = {"build", ".git", "third_party"}

_RAW_PREFIX = re.compile(r'(?:u8|u|U|L)?R"([^ ()\\\t\n]{0,16})\(')
_NOT_CALLS = {"noexcept", "decltype", "throw", "alignas", "sizeof", "alignof",
              "__attribute__", "__declspec", "requires", "static_assert"}


def _is_number_separator(text, i):
    """True when the quote at text[i] is a digit separator such as 1'000."""
    j = i
    while j > 0 and (text[j - 1].isalnum() or text[j - 1] in "_."):
        j -= 1
    return j < i and text[j].isdigit()


def blank_literals(text):
    """Returns text with comments, literals and preprocessor lines replaced by
    spaces; newlines are kept so line numbers stay valid."""
    out = list(text)
    n = len(text)
    i = 0
    line_start = True

    def blank(a, b):
        for k in range(a, b):
            if out[k] != "\n":
                out[k] = " "

    while i < n:
        c = text[i]
        if c == "\n":
            line_start = True
            i += 1
            continue
        if line_start and c in " \t":
            i += 1
            continue
        if line_start and c == "#":
            j = i
            while j < n:
                if text[j] == "\n" and text[j - 1] != "\\":
                    break
                if text.startswith("/*", j):  # a block comment may end the directive
                    end = text.find("*/", j + 2)
                    j = n if end < 0 else end + 2
                    continue
                j += 1
            blank(i, j)
            i = j
            continue
        line_start = False
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            while j < n and text[j - 1] == "\\":  # continued line comment
                k = text.find("\n", j + 1)
                j = n if k < 0 else k
            blank(i, j)
            i = j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            blank(i, j)
            i = j
            continue
        if c == "R" or (c in "uUL" and i + 1 < n and text[i + 1] in 'R8'):
            prev = text[i - 1] if i > 0 else " "
            m = _RAW_PREFIX.match(text, i)
            if m and not (prev.isalnum() or prev == "_"):
                close = ")" + m.group(1) + '"'
                j = text.find(close, m.end())
                j = n if j < 0 else j + len(close)
                blank(i, j)
                i = j
                continue
        if c == '"' or (c == "'" and not _is_number_separator(text, i)):
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            blank(i, j)
            i = j
            continue
        i += 1
    return "".join(out)


_TOKEN = re.compile(r"[A-Za-z_~][A-Za-z0-9_]*|\d[\w.']*|::|->|==|!=|<=|>=|&&|\|\||\S")


def tokenize(text, offset, line_of):
    """Tokens of text as (string, line) pairs."""
    return [(m.group(0), line_of(offset + m.start())) for m in _TOKEN.finditer(text)]


def _ident(tok):
    return tok[0].isalpha() or tok[0] in "_~"


def _strip_leading(tokens):
    """Drops access labels and template<...> headers at the start of a head."""
    changed = True
    while changed and tokens:
        changed = False
        if len(tokens) >= 2 and tokens[0][0] in ("public", "private", "protected") and tokens[1][0] == ":":
            tokens = tokens[2:]
            changed = True
        elif tokens[0][0] == "template" and len(tokens) > 1 and tokens[1][0] == "<":
            depth = 0
            for k in range(1, len(tokens)):
                t = tokens[k][0]
                depth += {"<": 1, ">": -1}.get(t, 0)
                if t == ">>":
                    depth -= 2
                if depth <= 0:
                    tokens = tokens[k + 1:]
                    changed = True
                    break
            else:
                return tokens
    return tokens


def _depth0(tokens):
    """Yields (index, token) for tokens outside (), [] and {}."""
    depth = 0
    for k, (t, _) in enumerate(tokens):
        if t in "([{" and len(t) == 1:
            if depth == 0:
                yield k, t
            depth += 1
        elif t in ")]}" and len(t) == 1:
            depth -= 1
        elif depth == 0:
            yield k, t


def _qualified_name(tokens, k):
    """The qualified name ending at tokens[k] (Foo::bar, Foo<T>::~Foo)."""
    parts = [tokens[k][0]]
    j = k
    while j >= 2 and tokens[j - 1][0] == "::":
        j -= 2
        if tokens[j][0] == ">":  # skip template arguments of the qualifier
            depth = 0
            while j >= 0:
                depth += {">": 1, "<": -1}.get(tokens[j][0], 0)
                if depth == 0:
                    break
                j -= 1
            j -= 1
            if j < 0:
                break
        if not _ident(tokens[j][0]):
            break
        parts.insert(0, tokens[j][0])
    return "::".join(parts), tokens[j][1] if j >= 0 else tokens[k][1]


_TRAILING = {"const", "volatile", "&", "&&", "override", "final", "mutable", "noexcept", "throw",
             "__attribute__", "constexpr", "try"}


def _close_of(toks, k):
    """Index of the token closing the bracket at toks[k]."""
    depth = 0
    for j in range(k, len(toks)):
        t = toks[j][0]
        if t in ("(", "[", "{"):
            depth += 1
        elif t in (")", "]", "}"):
            depth -= 1
            if depth == 0:
                return j
    return len(toks) - 1


def _only_qualifiers_after(toks, j):
    """True when toks[j:] holds only what may follow a parameter list (const, noexcept(...), ...)."""
    while j < len(toks):
        t = toks[j][0]
        if t in ("(", "["):
            j = _close_of(toks, j) + 1
            continue
        if t not in _TRAILING:
            return False
        j += 1
    return True


def function_name(tokens):
    """Name and line of the function whose head is tokens, or None."""
    toks = list(tokens)
    # The constructor initializer list and a trailing return type are not part of the name.
    for cut in ("->", ":"):
        seen_paren = False
        for k, t in _depth0(toks):
            if t == "(":
                seen_paren = True
            elif t == cut and seen_paren:
                toks = toks[:k]
                break
    for k, (t, _) in enumerate(toks):
        if t == "operator":
            name, line = _qualified_name(toks, k)
            j = k + 1
            if j + 1 < len(toks) and toks[j][0] == "(" and toks[j + 1][0] == ")":
                return name + "()", line
            rest = []
            while j < len(toks) and toks[j][0] != "(":
                rest.append(toks[j][0])
                j += 1
            sep = " " if rest and _ident(rest[0]) else ""
            return name + sep + "".join(rest), line
    groups = [k for k, t in _depth0(toks) if t == "("]
    for k in reversed(groups):
        if not _only_qualifiers_after(toks, _close_of(toks, k) + 1):
            continue
        if k > 0 and _ident(toks[k - 1][0]) and toks[k - 1][0] not in _NOT_CALLS:
            return _qualified_name(toks, k - 1)
    return None


def classify(head):
    """What the brace after head opens: ('scope', name), ('function', name, line) or ('skip',)."""
    toks = _strip_leading(head)
    words = [t for _, t in _depth0(toks)]
    if not toks:
        return ("skip",)
    if "namespace" in words or words[-1:] == ["extern"]:
        return ("scope", None)
    if "enum" in words:
        return ("skip",)
    eq = [k for k, t in _depth0(toks) if t == "=" and not (k > 0 and toks[k - 1][0] == "operator")]
    if eq:
        k = eq[0]
        if k + 1 < len(toks) and toks[k + 1][0] == "[" and k > 0 and _ident(toks[k - 1][0]):
            name, line = _qualified_name(toks, k - 1)
            return ("function", name, line)
        return ("skip",)
    has_paren = "(" in words
    for kw in ("class", "struct", "union"):
        if kw in words and not has_paren:
            k = words.index(kw)
            name = next((t for t in words[k + 1:] if _ident(t) and t not in ("final", "alignas")), None)
            return ("scope", name)
    if has_paren:
        found = function_name(toks)
        if found:
            return ("function",) + found
    return ("skip",)


def _match(text, i):
    """Index of the brace that closes the one at text[i]."""
    depth = 0
    n = len(text)
    while i < n:
        c = text[i]
        if c == "{":
            depth += 1
        elif c == "}":
            depth -= 1
            if depth == 0:
                return i
        i += 1
    return n - 1


def find_functions(source):
    """(name, line, body_lines) for every function defined at namespace or class scope."""
    text = blank_literals(source)
    newlines = [m.start() for m in re.finditer("\n", text)]

    def line_of(pos):
        lo, hi = 0, len(newlines)
        while lo < hi:
            mid = (lo + hi) // 2
            if newlines[mid] < pos:
                lo = mid + 1
            else:
                hi = mid
        return lo + 1

    result = []

    def scan(start, end, classes):
        head_start = start
        i = start
        while i < end:
            c = text[i]
            if c in ";}":
                head_start = i + 1
            elif c == "{":
                head = tokenize(text[head_start:i], head_start, line_of)
                kind = classify(head)
                # A brace inside a constructor initializer list (member_{x}) is not the body.
                if kind[0] == "function" and _in_initializer_list(head):
                    close = _match(text, i)
                    i = close + 1
                    continue
                close = _match(text, i)
                if kind[0] == "scope":
                    inner = classes + [kind[1]] if kind[1] else classes
                    scan(i + 1, close, inner)
                elif kind[0] == "function":
                    name = kind[1]
                    if classes and "::" not in name:
                        name = "::".join(classes + [name])
                    result.append((name, kind[2], line_of(close) - line_of(i) + 1))
                head_start = close + 1
                i = close + 1
                continue
            i += 1

    scan(0, len(text), [])
    return result


def _in_initializer_list(head):
    """True when head ends inside a constructor initializer list, right before
    a member's brace initializer (`: a_(1), b_`)."""
    toks = _strip_leading(head)
    seen_paren = False
    colon = None
    for k, t in _depth0(toks):
        if t == "(":
            seen_paren = True
        elif t == ":" and seen_paren:
            colon = k
            break
    if colon is None or not toks:
        return False
    last = toks[-1][0]
    return _ident(last) or last == ">"


def check_file(path, display, report):
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            source = f.read()
    except OSError as e:
        report.append(f"{display}:1: cannot read: {e.strerror}")
        return
    if path.endswith(FILE_EXTS):
        lines = source.count("\n") + (0 if source.endswith("\n") or not source else 1)
        if lines > MAX_FILE_LINES:
            report.append(f"{display}:1: file is {lines} lines (at most {MAX_FILE_LINES})")
    for name, line, length in find_functions(source):
        if length > MAX_FUNCTION_LINES:
            report.append(f"{display}:{line}: function {name} is {length} lines (at most {MAX_FUNCTION_LINES})")


def sources(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, dirs, files in os.walk(p):
            dirs[:] = sorted(d for d in dirs if d not in SKIP_DIRS)
            for f in sorted(files):
                if f.endswith(FUNCTION_EXTS):
                    yield os.path.join(root, f)


def main(argv):
    here = os.path.dirname(os.path.abspath(__file__))
    parser = argparse.ArgumentParser(
        description=f"List .cpp files over {MAX_FILE_LINES} lines and functions whose body is over "
                    f"{MAX_FUNCTION_LINES} lines (brace to brace), as file:line: ... Exits 1 when anything is listed, "
                    "0 otherwise, 2 when a path does not exist.")
    parser.add_argument("paths", nargs="*",
                        help="files or directories to check (default: " + ", ".join(DEFAULT_DIRS)
                             + " under --root)")
    parser.add_argument("--root", default=os.path.dirname(here),
                        help="source tree the default directories are in (default: this script's parent)")
    args = parser.parse_args(argv)
    paths = args.paths or [os.path.join(args.root, d) for d in DEFAULT_DIRS]
    missing = [p for p in paths if not os.path.exists(p)]
    if missing:
        for p in missing:
            print(f"{p}: no such file or directory", file=sys.stderr)
        return 2
    report = []
    for path in sources(paths):
        display = os.path.relpath(path, args.root) if not args.paths else path
        check_file(path, display, report)
    for line in report:
        print(line)
    return 1 if report else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
