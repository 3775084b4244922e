"""The key-line scan against hand-counted lines, and against tomllib on the keys it finds."""

import tomllib

from hypothesis import given, settings
from hypothesis import strategies as st

from bary_comp.recipe.lines import key_lines, key_text, line_of

TEXT = '''# a comment = not a key
version = 1

[inputs]
T0 = "a # not a comment"   # a comment
"quoted key" = 'lit[eral]'
dotted.part = 2
multi = """
fake = 1
[not.a.table]
"""
array = [
  1, # fake = 2
  [2, 3],
]
inline = { path = "x", layer = "y" }

[[inputs.light]]
name = "key"

[[inputs.light]]
name = "rim"
  [[inputs.light.chain]]
  name = "hue"

[ output ]
path = 'out.exr'
'''


def test_lines_of_tables_keys_and_array_elements():
    lines = key_lines(TEXT)
    assert lines[("version",)] == 2
    assert lines[("inputs",)] == 4
    assert lines[("inputs", "T0")] == 5
    assert lines[("inputs", "quoted key")] == 6
    assert lines[("inputs", "dotted", "part")] == 7
    assert lines[("inputs", "dotted")] == 7
    assert lines[("inputs", "multi")] == 8
    assert lines[("inputs", "array")] == 12
    assert lines[("inputs", "inline")] == 16
    assert lines[("inputs", "light", 0)] == 18
    assert lines[("inputs", "light", 0, "name")] == 19
    assert lines[("inputs", "light", 1, "name")] == 22
    assert lines[("inputs", "light", 1, "chain", 0, "name")] == 24
    assert lines[("output", "path")] == 27
    # Nothing inside strings, arrays or comments is taken for a key or a table.
    assert not any("fake" in k or "not" in k for k in lines)


def test_every_key_found_is_a_key_tomllib_reads():
    data = tomllib.loads(TEXT)
    for key in key_lines(TEXT):
        node = data
        for part in key:
            node = node[part]


def test_keys_without_a_line_take_the_nearest_one():
    lines = key_lines(TEXT)
    assert line_of(lines, ("inputs", "inline", "layer")) == 16
    assert line_of(lines, ("inputs", "light", 1, "weight")) == 21
    assert line_of(lines, ("render", "frames")) is None


def test_key_text():
    assert key_text(("inputs", "light", 1, "weight")) == "inputs.light#2.weight"
    assert key_text(("inputs", "a b")) == 'inputs."a b"'


# Documents made of tables, arrays of tables and keys whose values span lines, with comments and
# odd spacing: every key's line is the line its text is written on.
_name = st.from_regex(r"[a-z][a-z0-9_]{0,6}", fullmatch=True)
_value = st.sampled_from(
    [
        "1",
        '"s = [x]"',
        "'lit # no comment'",
        '"""\nmulti = 1\n[fake]\n"""',
        "'''\n[[fake]]\n'''",
        "[\n  1, # c = 2\n  [2, 3],\n]",
        '{ a = 1, b = "}" }',
        "2024-01-01",
        "true",
    ]
)
_pad = st.sampled_from(["", " ", "  "])
_comment = st.sampled_from(["", "  # note = 3", " #[x]"])


@st.composite
def documents(draw):
    lines: list[str] = []
    expected: dict[tuple, int] = {}

    def keys(table: tuple):
        for name in draw(st.lists(_name, max_size=4, unique=True)):
            lines.append(f"{draw(_pad)}{name}{draw(_pad)}={draw(_pad)}{draw(_value)}{draw(_comment)}")
            # The key's line is where its text starts: one after the lines before it.
            expected[table + (name,)] = len("\n".join(lines[:-1]).splitlines()) + 1 if lines[:-1] else 1

    keys(())
    tables = draw(st.lists(_name.map(lambda n: "T" + n), max_size=3, unique=True))  # never a key's name
    for name in tables:
        if draw(st.booleans()):
            for i in range(draw(st.integers(1, 2))):
                lines.append(f"[[{draw(_pad)}{name}{draw(_pad)}]]{draw(_comment)}")
                keys((name, i))
        else:
            lines.append(f"[{name}]{draw(_comment)}")
            keys((name,))
    return "\n".join(lines) + "\n", expected


@settings(max_examples=200)
@given(documents())
def test_the_line_of_every_key_in_generated_documents(doc):
    text, expected = doc
    tomllib.loads(text)  # the documents are valid TOML
    found = key_lines(text)
    for key, line in expected.items():
        assert found[key] == line, (key, text)
