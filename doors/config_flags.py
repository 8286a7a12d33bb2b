"""Command-line flags from a dataclass's fields: one ``--field-name`` per field, its type from the
annotation, its help from the field's docstring (the string under it) and its default.

So a configuration is declared once, as a dataclass, and its CLI follows it. Used by
``learning.train`` (every ``TrainConfig`` and ``ModelConfig`` field) and ``learning.experiments``
(the fields it passes on to each run). Pure standard library.

Every flag defaults to None, so that the flags given explicitly can be told from the others
(:func:`given_values`); the dataclass's own default is what applies, and the help states it.

A count (of doors, workers, repeats) is checked by the dataclass, in ``__post_init__``, with
:func:`check_positive`: the one check and the one wording, ``jobs must be a positive integer,
got 0``, which a CLI shows as ``--jobs must be a positive integer, got 0`` (:func:`from_flags`,
:func:`flag_message`).
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import inspect
import textwrap
import types
import typing
from collections.abc import Callable, Collection, Mapping, Sequence
from typing import Any, NoReturn, Protocol, TypeVar

T = TypeVar("T")

POSITIVE = "must be a positive integer"
"""The one wording of a count that is below 1 (:func:`check_positive`)."""


class _Failing(Protocol):
    """A parser whose ``error`` ends the program (``doors.cli.ArgumentParser``'s is one line)."""

    def error(self, message: str) -> NoReturn: ...


def field_docs(cls: type) -> dict[str, str]:
    """Each field's docstring (the string under it in the class body), whitespace collapsed."""
    definition = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0]
    assert isinstance(definition, ast.ClassDef)
    body = definition.body
    docs = {}
    for node, after in zip(body, body[1:], strict=False):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            docs[node.target.id] = " ".join(after.value.value.split())
    return docs


def add_flags(
    parser: argparse._ActionsContainer,
    defaults: Any,
    *,
    only: Collection[str] | None = None,
    choices: Mapping[str, Sequence[Any]] | None = None,
    described: Mapping[str, str] | None = None,
    nargs: Mapping[str, str] | None = None,
    metavars: Mapping[str, str] | None = None,
    types: Mapping[str, Callable[[str], Any]] | None = None,
    switches: Collection[str] = (),
    prefix: str = "",
) -> None:
    """Add ``--field-name`` for every field of the dataclass instance ``defaults`` (nested
    dataclasses aside), or for the fields named in ``only``; ``--PREFIX-field-name`` with a
    ``prefix`` (the flags of a nested dataclass, or of fields passed on to another command).

    ``bool`` fields take ``true``/``false``, ``tuple[T, ...]`` fields one or more ``T`` (or as
    ``nargs`` (field -> argparse nargs) says, ``"*"`` for none or more), and ``T | None``
    fields a ``T``. ``choices`` (field -> allowed values) restricts a flag;
    ``described`` (field -> text) states a default in words, for a field whose default is None
    (``""``: none stated, as for an empty tuple).
    ``metavars`` (field -> name) names a flag's value in the usage, ``types`` (field -> argparse
    type) parses it otherwise than its annotation says, and the ``bool`` fields in ``switches``
    are flags without a value (``--no-plot``: given, True; the help states no default unless
    ``described`` does). The help is the field's docstring, then ``(default: ...)``.
    """
    docs = field_docs(type(defaults))
    hints = typing.get_type_hints(type(defaults))
    for f in dataclasses.fields(defaults):
        if dataclasses.is_dataclass(hints[f.name]) or (only is not None and f.name not in only):
            continue
        value = getattr(defaults, f.name)
        base = _base_type(hints[f.name])
        options: dict[str, Any] = {"choices": (choices or {}).get(f.name)}
        if f.name in switches:
            options = {"action": "store_true", "default": None}
            shown = (described or {}).get(f.name)
        elif base is bool:
            options.update(type=boolean, metavar="{true,false}")
            shown = str(value).lower()
        elif typing.get_origin(base) is tuple:
            options.update(type=typing.get_args(base)[0], nargs=(nargs or {}).get(f.name, "+"))
            shown = (described or {}).get(f.name, " ".join(map(str, value or ())))
        else:
            options["type"] = base
            shown = (described or {}).get(f.name, value)
        if f.name in (types or {}):
            options["type"] = (types or {})[f.name]
        if f.name in (metavars or {}):
            options["metavar"] = (metavars or {})[f.name]
        default = "" if shown is None or shown == "" else f" (default: {shown})"
        help_text = (docs.get(f.name, "") + default).replace("%", "%%")
        flag = "-".join(filter(None, (prefix, f.name.replace("_", "-"))))
        parser.add_argument(f"--{flag}", help=help_text, **options)


def given_values(
    args: argparse.Namespace,
    *classes: type,
    only: Collection[str] | None = None,
    prefix: str = "",
) -> dict[str, Any]:
    """The fields of the dataclasses ``classes`` (or those of them named in ``only``) that
    flags of :func:`add_flags` (with the same ``prefix``) set in ``args``: field name ->
    value; a flag not given is None and left out."""
    names = [f.name for cls in classes for f in dataclasses.fields(cls)]
    names = [name for name in names if only is None or name in only]
    dest = prefix.replace("-", "_") + "_" if prefix else ""
    values = {name: getattr(args, dest + name, None) for name in names}
    return {name: value for name, value in values.items() if value is not None}


def flag_message(error: Exception, prefix: str = "") -> str:
    """A configuration's error ``field reason`` (``"max_doors must be at least 1, got 0"``) as
    the flag's: ``--PREFIX-field-name reason``, for the parser's one-line error."""
    field, _, reason = str(error).partition(" ")
    flag = "-".join(filter(None, (prefix, field.replace("_", "-"))))
    return f"--{flag} {reason}"


def check_positive(config: Any, *names: str, error: type[Exception] = ValueError) -> None:
    """Raise ``error("name must be a positive integer, got value")`` for the first of the fields
    ``names`` of ``config`` (a dataclass, in its ``__post_init__``) that is set (not None) and
    below 1, or holds such a value (a tuple of counts): the one check of a count, for the flags
    and the configurations alike."""
    for name in names:
        value = getattr(config, name)
        for count in value if isinstance(value, tuple | list) else (value,):
            if count is not None and count < 1:
                raise error(f"{name} {POSITIVE}, got {count!r}")


def from_flags(parser: _Failing, args: argparse.Namespace, cls: type[T], prefix: str = "") -> T:
    """The dataclass ``cls`` of the flags :func:`add_flags` made for it (its defaults for the
    flags not given); a bad value (a ``ValueError`` of its ``__post_init__``, such as
    :func:`check_positive`'s) is the parser's error, naming the flag (:func:`flag_message`)."""
    values = given_values(args, cls, prefix=prefix)
    values = {name: tuple(v) if isinstance(v, list) else v for name, v in values.items()}
    try:
        return cls(**values)
    except ValueError as error:
        parser.error(flag_message(error, prefix))


def boolean(text: str) -> bool:
    """``true``/``1``/``yes`` or ``false``/``0``/``no`` (any case), as an argparse type."""
    if text.lower() in ("true", "1", "yes"):
        return True
    if text.lower() in ("false", "0", "no"):
        return False
    raise argparse.ArgumentTypeError(f"expected true or false, got {text!r}")


def _base_type(annotation: Any) -> Any:
    """``int`` of ``int | None``; anything else as it is."""
    args = [a for a in typing.get_args(annotation) if a is not type(None)]
    if typing.get_origin(annotation) in (typing.Union, types.UnionType) and len(args) == 1:
        return args[0]
    return annotation
