"""Error paths of the spec parser: what the messages say, and where."""

from __future__ import annotations

import os

import pytest

from lgts.errors import InputError, LgtsError, SpecSyntaxError, UnknownNameError
from lgts.logic import parse, parse_file


def test_unclosed_parenthesis():
    with pytest.raises(SpecSyntaxError, match="line 1, column 11") as info:
        parse("F(a & G(b)  ")
    err = info.value
    assert "unexpected end of input" in str(err)
    assert "')'" in str(err)
    assert err.line == 1 and err.column == 11


def test_unknown_operator():
    with pytest.raises(SpecSyntaxError, match="unexpected character '\\?'") as info:
        parse("a ? b")
    assert info.value.column == 3
    assert "    a ? b\n      ^" in str(info.value)


def test_unknown_word_operator_is_an_unexpected_token():
    with pytest.raises(SpecSyntaxError, match="unexpected token 'until'.*line 1, column 3"):
        parse("a until b")


def test_dangling_binary_operator():
    with pytest.raises(SpecSyntaxError, match="unexpected end of input") as info:
        parse("G a &")
    assert "an atom name" in str(info.value)
    with pytest.raises(SpecSyntaxError, match="unexpected token 'U'.*line 1, column 1"):
        parse("U b")


def test_empty_file(tmp_path):
    path = tmp_path / "empty.ltlf"
    path.write_text("# nothing but a comment\n\n")
    with pytest.raises(SpecSyntaxError, match="empty formula") as info:
        parse_file(path)
    assert str(path) in str(info.value)


def test_bad_dialect_line():
    with pytest.raises(SpecSyntaxError, match="unknown dialect 'spt'; did you mean 'spot'"):
        parse("%dialect spt\nX a")
    with pytest.raises(SpecSyntaxError, match="bad directive"):
        parse("%dialct spot\nX a")
    with pytest.raises(UnknownNameError, match="did you mean 'spot'"):
        parse("a", dialect="sopt")


def test_error_position_on_later_line(tmp_path):
    path = tmp_path / "spec.ltlf"
    path.write_text("G !At(Lava)\n& F(At(Green_Goal) &)\n")
    with pytest.raises(SpecSyntaxError) as info:
        parse_file(path)
    err = info.value
    assert (err.file, err.line, err.column, err.token) == (str(path), 2, 21, ")")
    assert str(err).startswith(f"{path}:2:21: unexpected token ')'")


def test_errors_share_a_root_and_refine_builtins():
    with pytest.raises(ValueError):
        parse("(")
    with pytest.raises(LgtsError):
        parse("(")


def test_keywords_never_read_as_atoms():
    for text in ("a & U", "F G", "U b", "a | X"):
        with pytest.raises(SpecSyntaxError):
            parse(text)


def test_empty_quoted_atom_is_a_located_syntax_error():
    with pytest.raises(SpecSyntaxError) as info:
        parse('F(a &\n  "" )', file="spec.ltlf")
    err = info.value
    assert (err.line, err.column) == (2, 3)
    assert "empty quoted atom" in str(err) and str(err).startswith("spec.ltlf:2:3:")


@pytest.mark.skipif(not os.path.exists("/dev/zero"), reason="no /dev/zero")
def test_an_endless_file_is_refused_at_the_size_limit(monkeypatch):
    import lgts.logic.parser

    monkeypatch.setattr(lgts.logic.parser, "MAX_JSON_BYTES", 1000)
    with pytest.raises(InputError, match="^/dev/zero: larger than the limit of 1,000 bytes$"):
        parse_file("/dev/zero")
    with pytest.raises(InputError, match="larger than the limit"):
        lgts.logic.parser.file_dialect("/dev/zero")
