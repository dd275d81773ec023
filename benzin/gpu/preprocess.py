"""A small, strict WGSL preprocessor: #include, #define, #if/#ifdef/#ifndef/#elif/#else/#endif.

Strictness (errors name the original file and line):
- an unknown directive, an unterminated ``#if``, a stray ``#else``/``#endif``;
- an identifier in an ``#if`` expression that is neither defined nor inside ``defined(...)``;
- an ``#include`` of a file that does not exist.
Each file is included at most once per module (include guards are implicit). The output keeps a line
map (output line -> (file, line)) so compiler errors point at the source the author wrote.
"""

from __future__ import annotations

import re

from ..errors import ShaderError

_DIRECTIVE = re.compile(r"^\s*#\s*(\w+)\s*(.*?)\s*$")
_IDENT = re.compile(r"\b[A-Za-z_]\w*\b")
_TOKEN = re.compile(r"\s*(&&|\|\||==|!=|<=|>=|[()!<>+\-*]|\d+|[A-Za-z_]\w*)")


class Preprocessed:
    """The output text and its line map."""

    def __init__(self, text: str, line_map: list, files: list):
        self.text = text
        self.line_map = line_map  # index = output line - 1 -> (file, line)
        self.files = files  # every file that went in (for cache invalidation / stats)

    def origin(self, out_line: int):
        if 1 <= out_line <= len(self.line_map):
            return self.line_map[out_line - 1]
        return (self.files[0] if self.files else "?", out_line)


def _eval_condition(expr: str, defines: dict, file: str, line: int) -> bool:
    """Evaluate a #if expression over integer defines, without eval()."""
    tokens = []
    pos = 0
    while pos < len(expr):
        m = _TOKEN.match(expr, pos)
        if not m:
            raise ShaderError(file, line, f"cannot parse #if expression {expr!r}")
        tokens.append(m.group(1))
        pos = m.end()
        while pos < len(expr) and expr[pos].isspace():
            pos += 1
    i = 0

    def peek():
        return tokens[i] if i < len(tokens) else None

    def take(expected=None):
        nonlocal i
        tok = peek()
        if tok is None or (expected is not None and tok != expected):
            raise ShaderError(file, line, f"bad #if expression {expr!r}: expected {expected or 'a value'}")
        i += 1
        return tok

    def value_of(name):
        if name not in defines:
            raise ShaderError(file, line, f"#if uses {name!r}, which is not defined (use defined({name}))")
        v = defines[name]
        try:
            return int(v) if v not in (None, "") else 1
        except (TypeError, ValueError):
            raise ShaderError(file, line, f"#if uses {name!r} = {v!r}, which is not an integer") from None

    def primary():
        tok = take()
        if tok == "(":
            v = disjunction()
            take(")")
            return v
        if tok == "!":
            return int(not primary())
        if tok == "-":
            return -primary()
        if tok == "defined":
            paren = peek() == "("
            if paren:
                take("(")
            name = take()
            if paren:
                take(")")
            return int(name in defines)
        if tok.isdigit():
            return int(tok)
        if _IDENT.fullmatch(tok):
            return value_of(tok)
        raise ShaderError(file, line, f"bad token {tok!r} in #if expression {expr!r}")

    def comparison():
        v = primary()
        while peek() in ("==", "!=", "<", ">", "<=", ">="):
            op = take()
            r = primary()
            v = int({"==": v == r, "!=": v != r, "<": v < r, ">": v > r, "<=": v <= r, ">=": v >= r}[op])
        return v

    def conjunction():
        v = comparison()
        while peek() == "&&":
            take()
            r = comparison()
            v = int(bool(v) and bool(r))
        return v

    def disjunction():
        v = conjunction()
        while peek() == "||":
            take()
            r = conjunction()
            v = int(bool(v) or bool(r))
        return v

    result = disjunction()
    if peek() is not None:
        raise ShaderError(file, line, f"trailing tokens in #if expression {expr!r}")
    return bool(result)


def preprocess(name: str, read, defines: dict | None = None) -> Preprocessed:
    """Preprocess file ``name``; ``read(name) -> str`` loads a file (raises FileNotFoundError)."""
    defines = {k: ("" if v is True else v) for k, v in (defines or {}).items() if v is not False and v is not None}
    out_lines, line_map, files = [], [], []
    included = set()

    def substitute(text):
        valued = {k: str(v) for k, v in defines.items() if v != ""}
        if not valued:
            return text
        return _IDENT.sub(lambda m: valued.get(m.group(0), m.group(0)), text)

    def run(fname, include_line=None, includer=None):
        if fname in included:
            return
        included.add(fname)
        try:
            source = read(fname)
        except FileNotFoundError:
            if includer is None:
                raise ShaderError(fname, 0, "shader file not found") from None
            raise ShaderError(includer, include_line, f"#include {fname!r}: file not found") from None
        files.append(fname)
        # stack of (this branch active, some branch already taken, parent active, opened at line)
        stack = []
        active = True
        for lineno, line in enumerate(source.splitlines(), 1):
            m = _DIRECTIVE.match(line)
            if not m:
                if active:
                    out_lines.append(substitute(line))
                    line_map.append((fname, lineno))
                continue
            word, rest = m.group(1), m.group(2)
            if word in ("if", "ifdef", "ifndef"):
                if word == "if":
                    cond = active and _eval_condition(rest, defines, fname, lineno)
                elif not rest:
                    raise ShaderError(fname, lineno, f"#{word} needs a name")
                else:
                    cond = (rest.split()[0] in defines) == (word == "ifdef")
                stack.append([active and cond, active and cond, active, lineno])
                active = active and cond
            elif word == "elif":
                if not stack:
                    raise ShaderError(fname, lineno, "#elif without #if")
                top = stack[-1]
                cond = top[2] and not top[1] and _eval_condition(rest, defines, fname, lineno)
                top[0] = cond
                top[1] = top[1] or cond
                active = cond
            elif word == "else":
                if not stack:
                    raise ShaderError(fname, lineno, "#else without #if")
                top = stack[-1]
                top[0] = top[2] and not top[1]
                top[1] = True
                active = top[0]
            elif word == "endif":
                if not stack:
                    raise ShaderError(fname, lineno, "#endif without #if")
                stack.pop()
                active = stack[-1][0] if stack else True
            elif not active:
                continue
            elif word == "include":
                target = rest.strip().strip('"<>')
                if not target:
                    raise ShaderError(fname, lineno, "#include needs a file name")
                run(target, lineno, fname)
            elif word == "define":
                parts = rest.split(None, 1)
                if not parts:
                    raise ShaderError(fname, lineno, "#define needs a name")
                defines[parts[0]] = parts[1] if len(parts) > 1 else ""
            elif word == "undef":
                defines.pop(rest.strip(), None)
            else:
                raise ShaderError(fname, lineno, f"unknown directive #{word}")
        if stack:
            raise ShaderError(fname, stack[-1][3], "#if without #endif")

    run(name)
    return Preprocessed("\n".join(out_lines) + "\n", line_map, files)
