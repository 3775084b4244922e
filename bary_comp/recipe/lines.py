"""The line of every key of a TOML text, for messages (``tomllib`` keeps no positions).

:func:`key_lines` scans text that ``tomllib`` has already accepted: ``[table]`` and
``[[array]]`` headers, ``key = value`` lines with bare, quoted and dotted keys, and the values
only far enough to step over them (strings of every kind, arrays and inline tables across
lines, comments). A key is a tuple of names, with the 0-based index of each array-of-tables
element after its name: ``("inputs", "light", 1, "weight")`` is ``weight`` in the second
``[[inputs.light]]``. Keys inside an inline table or an array have no line of their own:
:func:`line_of` gives them the line of the nearest key that has one.
"""

from __future__ import annotations

Key = tuple[str | int, ...]

_BARE = set("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789_-")


class _Scanner:
    def __init__(self, text: str):
        self.text = text
        self.pos = 0
        self.line = 1

    def peek(self, n: int = 1) -> str:
        return self.text[self.pos : self.pos + n]

    def advance(self, n: int = 1) -> None:
        self.line += self.text.count("\n", self.pos, self.pos + n)
        self.pos += n

    def skip_blank(self, *, newlines: bool) -> None:
        """Spaces and tabs (and newlines and comments when ``newlines``)."""
        while self.pos < len(self.text):
            ch = self.text[self.pos]
            if ch in " \t\r" or (newlines and ch == "\n"):
                self.advance()
            elif ch == "#" and newlines:
                self.skip_comment()
            else:
                return

    def skip_comment(self) -> None:
        end = self.text.find("\n", self.pos)
        self.advance((len(self.text) if end < 0 else end) - self.pos)

    def string(self) -> str:
        """A basic or literal string, single- or multi-line, starting here; its value."""
        quote = self.peek()
        triple = self.peek(3) == quote * 3
        self.advance(3 if triple else 1)
        out = []
        while self.pos < len(self.text):
            if triple and self.peek(3) == quote * 3:
                # Up to two quotes just before the closing three belong to the string.
                while self.peek(4) == quote * 4:
                    out.append(quote)
                    self.advance()
                self.advance(3)
                return "".join(out)
            ch = self.text[self.pos]
            if not triple and ch == quote:
                self.advance()
                return "".join(out)
            if ch == "\\" and quote == '"':
                out.append(self.text[self.pos : self.pos + 2])
                self.advance(2)
                continue
            out.append(ch)
            self.advance()
        return "".join(out)

    def key(self) -> list[str]:
        """A dotted key (``a."b c".d``): its parts. Escapes in quoted parts are kept as written
        (they do not occur in recipe keys)."""
        parts = []
        while True:
            self.skip_blank(newlines=False)
            if self.peek() in ('"', "'"):
                parts.append(self.string())
            else:
                start = self.pos
                while self.pos < len(self.text) and self.text[self.pos] in _BARE:
                    self.advance()
                parts.append(self.text[start : self.pos])
            self.skip_blank(newlines=False)
            if self.peek() != ".":
                return parts
            self.advance()

    def skip_value(self) -> None:
        """One value: a string, an array or inline table (to its closing bracket), else a
        scalar (to the end of the line or a comment)."""
        depth = 0
        while self.pos < len(self.text):
            ch = self.text[self.pos]
            if ch in ('"', "'"):
                self.string()
            elif ch in "[{":
                depth += 1
                self.advance()
            elif ch in "]}":
                depth -= 1
                self.advance()
            elif ch == "#":
                if not depth:
                    return
                self.skip_comment()
            elif ch == "\n" and not depth:
                return
            else:
                self.advance()
            if not depth and ch in "]}\"'":
                return


def key_lines(text: str) -> dict[Key, int]:
    """The 1-based line of every table header and key in ``text`` (valid TOML)."""
    lines: dict[Key, int] = {}
    arrays: dict[Key, int] = {}  # array of tables -> elements so far
    table: Key = ()
    s = _Scanner(text)
    while True:
        s.skip_blank(newlines=True)
        if s.pos >= len(s.text):
            return lines
        line = s.line
        if s.peek() == "[":
            double = s.peek(2) == "[["
            s.advance(2 if double else 1)
            names = s.key()
            s.advance(2 if double else 1)
            path = _resolve(names[:-1], arrays) + (names[-1],)
            if double:
                arrays[path] = arrays.get(path, 0) + 1
                lines.setdefault(path, line)
                table = path + (arrays[path] - 1,)
            else:
                table = _resolve(names, arrays)
            lines[table] = line
            continue
        names = s.key()
        for i in range(1, len(names) + 1):
            lines.setdefault(table + tuple(names[:i]), line)
        s.advance()  # "="
        s.skip_blank(newlines=False)
        s.skip_value()


def _resolve(names: list[str], arrays: dict[Key, int]) -> Key:
    """A header's names as a key: an array of tables named on the way stands for its last element."""
    path: Key = ()
    for name in names:
        path += (name,)
        if path in arrays:
            path += (arrays[path] - 1,)
    return path


def line_of(lines: dict[Key, int], key: Key) -> int | None:
    """The line of ``key``, else of the nearest enclosing key or table that has one."""
    while key:
        if key in lines:
            return lines[key]
        key = key[:-1]
    return None


def key_text(key: Key) -> str:
    """``inputs.light#2.weight``: names joined by dots, an array element's 1-based number after ``#``."""
    out = ""
    for part in key:
        if isinstance(part, int):
            out += f"#{part + 1}"
        else:
            shown = part if part and set(part) <= _BARE else '"' + part.replace('"', '\\"') + '"'
            out += ("." if out else "") + shown
    return out
