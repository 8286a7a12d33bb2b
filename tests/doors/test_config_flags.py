"""doors.config_flags: a dataclass's fields become typed, documented flags that set them."""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field

import pytest

from doors.cli import ArgumentParser
from doors.config_flags import (
    add_flags,
    boolean,
    check_positive,
    field_docs,
    flag_message,
    from_flags,
    given_values,
)


@dataclass(frozen=True)
class Inner:
    depth: int = 2
    """How deep."""


@dataclass(frozen=True)
class Settings:
    """A configuration of every kind of field."""

    name: str = "door"
    """What it is called."""
    size: int | None = None
    """Its size; None: as large as it gets."""
    share: float = 0.5
    """The share of 100 % it takes."""
    loud: bool = False
    """Whether it says so."""
    widths: tuple[int, ...] = (1, 2)
    """One width per layer."""
    colour: str = "red"
    undocumented: int = 3
    inner: Inner = field(default_factory=Inner)
    """Nested: no flag of its own."""


def parser_of(**options) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="p")
    add_flags(parser, Settings(), **options)
    return parser


def test_field_docs_are_the_strings_under_the_fields():
    docs = field_docs(Settings)
    assert docs["size"] == "Its size; None: as large as it gets."
    assert docs["share"] == "The share of 100 % it takes."
    assert "colour" not in docs and "undocumented" not in docs


def test_every_field_is_a_typed_flag_that_defaults_to_none():
    parser = parser_of()
    flags = {a.dest: a for a in parser._actions if a.dest != "help"}
    assert list(flags) == ["name", "size", "share", "loud", "widths", "colour", "undocumented"]
    assert vars(parser.parse_args([])) == dict.fromkeys(flags)
    args = parser.parse_args(
        ["--size", "4", "--share", "0.25", "--loud", "YES", "--widths", "3", "4", "5"]
    )
    assert (args.size, args.share, args.loud, args.widths) == (4, 0.25, True, [3, 4, 5])
    assert parser.parse_args(["--loud", "false"]).loud is False
    with pytest.raises(SystemExit):
        parser.parse_args(["--size", "big"])
    with pytest.raises(SystemExit):
        parser.parse_args(["--loud", "maybe"])


def test_help_is_the_docstring_and_the_default():
    flags = {a.dest: a.help for a in parser_of(described={"size": "the most"})._actions}
    assert flags["name"] == "What it is called. (default: door)"
    assert flags["size"] == "Its size; None: as large as it gets. (default: the most)"
    assert flags["share"] == "The share of 100 %% it takes. (default: 0.5)"  # argparse's %
    assert flags["loud"] == "Whether it says so. (default: false)"
    assert flags["widths"] == "One width per layer. (default: 1 2)"
    assert flags["undocumented"] == " (default: 3)"
    assert "(default" not in parser_of()._option_string_actions["--size"].help
    parser_of().format_help()  # the % signs are escaped for argparse


def test_only_and_choices():
    parser = parser_of(only=["colour", "share"], choices={"colour": ("red", "blue")})
    assert [a.dest for a in parser._actions if a.dest != "help"] == ["share", "colour"]
    assert parser.parse_args(["--colour", "blue"]).colour == "blue"
    with pytest.raises(SystemExit):
        parser.parse_args(["--colour", "green"])


def test_given_values_are_the_flags_set():
    parser = parser_of()
    add_flags(parser, Inner())  # the nested dataclass's fields, as flags of their own
    args = parser.parse_args(["--size", "0", "--loud", "false", "--name", "x", "--depth", "5"])
    assert given_values(args, Settings) == {"name": "x", "size": 0, "loud": False}
    assert given_values(args, Settings, only=["size", "share"]) == {"size": 0}
    both = given_values(args, Settings, Inner)
    assert both == {"name": "x", "size": 0, "loud": False, "depth": 5}


def test_a_prefix_names_the_flags_and_given_values_reads_them_back():
    parser = parser_of(only=["size", "loud"])
    add_flags(parser, Inner(), prefix="inner")
    add_flags(parser, Settings(), only=["size"], prefix="other-door")
    assert (
        "--inner-depth" in parser._option_string_actions
        and "--depth" not in parser._option_string_actions
    )
    args = parser.parse_args(["--size", "1", "--inner-depth", "5", "--other-door-size", "7"])
    assert given_values(args, Inner, prefix="inner") == {"depth": 5}
    assert given_values(args, Settings, prefix="other-door") == {"size": 7}
    assert given_values(args, Settings) == {"size": 1}
    assert parser._option_string_actions["--inner-depth"].help == "How deep. (default: 2)"


def test_boolean_names_what_it_expected():
    assert boolean("True") is True and boolean("0") is False
    with pytest.raises(argparse.ArgumentTypeError, match="expected true or false, got 'y'"):
        boolean("y")


def test_a_fields_error_names_its_flag():
    error = ValueError("max_doors must be at least 1, got 0")
    assert flag_message(error) == "--max-doors must be at least 1, got 0"
    assert flag_message(error, prefix="adapt") == "--adapt-max-doors must be at least 1, got 0"


@dataclass(frozen=True)
class Counts:
    """A CLI's options: counts, checked by the one validator."""

    doors: int = 8
    """how many doors"""
    limit: int | None = None
    """at most this many"""
    cores: tuple[int, ...] = (1, 2)
    """core counts"""
    quiet: bool = False
    """say nothing"""

    def __post_init__(self) -> None:
        check_positive(self, "doors", "limit", "cores")


def test_check_positive_is_one_check_and_one_wording():
    Counts(limit=None)  # not set: not checked
    for bad, message in (
        ({"doors": 0}, "doors must be a positive integer, got 0"),
        ({"limit": -2}, "limit must be a positive integer, got -2"),
        ({"cores": (4, 0)}, "cores must be a positive integer, got 0"),
    ):
        with pytest.raises(ValueError, match=f"^{message}$"):
            Counts(**bad)

    class Refused(Exception):
        pass

    with pytest.raises(Refused, match="^size must be a positive integer, got 0$"):
        check_positive(Settings(size=0), "size", error=Refused)


def test_from_flags_builds_the_options_and_names_the_flag_of_a_bad_count(capsys):
    parser = ArgumentParser(prog="p")
    add_flags(parser, Counts(), switches=["quiet"], metavars={"limit": "N"}, types={"doors": int})
    assert from_flags(parser, parser.parse_args([]), Counts) == Counts()
    options = from_flags(parser, parser.parse_args(["--cores", "3", "--quiet"]), Counts)
    assert options == Counts(cores=(3,), quiet=True)  # a tuple, as the field says
    assert "--limit N" in parser.format_usage()
    assert parser._option_string_actions["--quiet"].help == "say nothing"
    with pytest.raises(SystemExit) as exc:
        from_flags(parser, parser.parse_args(["--doors", "0"]), Counts)
    assert exc.value.code == 2
    assert capsys.readouterr().err == "p: error: --doors must be a positive integer, got 0\n"


def test_an_options_parser_has_each_fields_flag_and_names_its_default():
    from dataclasses import dataclass

    from doors.cli import options_parser

    @dataclass(frozen=True)
    class Options:
        doors: int = 20
        """doors to time"""

    parser = options_parser(Options(), prog="python -m x", description="Time x.")
    assert parser.prog == "python -m x" and parser.description == "Time x."
    assert "doors to time (default: 20)" in " ".join(parser.format_help().split())
    assert parser.parse_args(["--doors", "3"]).doors == 3
