"""A reader of CLIPS source text into nested lists that remember their line (for static checks)."""

from __future__ import annotations

import re

_TOKEN = re.compile(r'\s+|;[^\n]*|"(?:[^"\\]|\\.)*"|[()]|[^\s()";]+')


class SList(list):
    """A parenthesised list of atoms (str) and SLists, with the line its "(" is on."""

    line: int = 0

    @property
    def head(self) -> str | None:
        """The first item when it is an atom (a construct, function or template name)."""
        return self[0] if self and isinstance(self[0], str) and not isinstance(self[0], Text) else None


class Text(str):
    """A string literal (its quotes dropped), apart from symbols and variables."""


def read(text: str) -> list[SList]:
    """The top-level lists of CLIPS text (atoms outside lists and unbalanced ")" are ignored)."""
    top: list[SList] = []
    stack: list[SList] = []
    line = 1
    for m in _TOKEN.finditer(text):
        tok = m.group(0)
        if tok == "(":
            lst = SList()
            lst.line = line
            (stack[-1] if stack else top).append(lst)
            stack.append(lst)
        elif tok == ")":
            if stack:
                stack.pop()
        elif not tok[0].isspace() and tok[0] != ";" and stack:
            stack[-1].append(Text(tok[1:-1]) if tok[0] == '"' else tok)
        line += tok.count("\n")
    return [x for x in top if isinstance(x, SList)]


def walk(node):
    """Every SList in `node`, itself included, depth first."""
    if isinstance(node, SList):
        yield node
        for item in node:
            yield from walk(item)
