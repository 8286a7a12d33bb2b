"""Shared command-line conventions of the project's tools (doors, planning, learning, bench).

Every CLI error is one line on stderr, ``prog: error: what is wrong``, with exit status 2 and no
traceback; ``--help`` still prints the full usage. That includes a missing extra: each CLI module
imports what its extra brings inside :func:`needs_extra`, and runs as a script through
:func:`run_cli`::

    from doors.cli import ArgumentParser, needs_extra, run_cli

    with needs_extra(__name__, "data"):  # zarr, the renderer, ...
        import zarr

    def main(argv: list[str] | None = None) -> int: ...

    if __name__ == "__main__":
        run_cli(main, "data")

so that ``python -m doors.generate`` without the ``data`` extra prints ``python -m
doors.generate: error: zarr is not installed; install it with: pip install 'ssnp-doors[data]'``
and exits with status 2, and a closed stdout (``... | head``) ends it quietly.

The errors a command expects from the library (a damaged store, a run that is not complete)
reach the user through :func:`reports_errors`, which wraps ``main``: the same one line, and
the exit status the error names (``exit_status``, 2 unless it says otherwise).
"""

from __future__ import annotations

import argparse
import functools
import os
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

from doors.errors import MissingExtra

OWN_PACKAGES = ("doors", "planning", "learning", "bench")
"""This project's top-level packages: a module of theirs that is missing is a bug, not an
extra to install."""

CLOSED_STDOUT = 141
"""Exit status when the reader of stdout went away (``| head``): 128 + SIGPIPE, what a shell
reports for a program that signal ended."""


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose errors are a single line (no usage dump)."""

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.fail(message)

    def fail(self, message: str) -> NoReturn:
        """Print ``prog: error: message`` on stderr and exit with status 2."""
        fail(self.prog, message)


def options_parser(
    options: Any, *, prog: str | None = None, description: str | None = None, **flags: Any
) -> ArgumentParser:
    """A command line whose flags are the fields of the options dataclass instance ``options``
    (:func:`doors.config_flags.add_flags` with ``flags``), each help naming its own default."""
    from doors.config_flags import add_flags

    parser = ArgumentParser(
        prog=prog, description=description, formatter_class=argparse.HelpFormatter
    )
    add_flags(parser, options, **flags)
    return parser


def fail(prog: str, message: str) -> NoReturn:
    """Print ``prog: error: message`` on stderr, on one line whatever the message, and exit with
    status 2."""
    message = " ".join(str(message).split())
    sys.stderr.write(f"{prog}: error: {message}\n")
    sys.exit(2)


def reports_errors(
    prog: str, *errors: type[BaseException]
) -> Callable[[Callable[..., int]], Callable[..., int]]:
    """Decorate a CLI's ``main(argv, ...) -> int``: an error of the types ``errors`` becomes one
    line on stderr, ``prog: error: message``, and ``main`` returns the error's
    ``exit_status`` attribute (2 if it has none)."""

    def wrap(main: Callable[..., int]) -> Callable[..., int]:
        @functools.wraps(main)
        def reported(*args: Any, **kwargs: Any) -> int:
            try:
                return main(*args, **kwargs)
            except errors as error:
                message = " ".join(str(error).split())
                sys.stderr.write(f"{prog}: error: {message}\n")
                return getattr(error, "exit_status", 2)

        return reported

    return wrap


def random_seed(text: str) -> int:
    """``argparse`` type of a random seed: a non-negative integer, of any size (what numpy's
    ``default_rng`` and ``SeedSequence`` accept)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid int value: {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {value}")
    return value


@contextmanager
def needs_extra(name: str, extra: str | None) -> Iterator[None]:
    """Code (a CLI module's imports, its run) that needs the pip extra ``extra``.

    A module missing inside the block becomes :class:`~doors.errors.MissingExtra`: a
    ``ModuleNotFoundError`` of a module that is not this project's names ``extra`` (the one the
    whole CLI needs); a ``MissingExtra`` (from :func:`doors.errors.require`) keeps the extra it
    names. In the module run as a script (``name == "__main__"``) that is one line on stderr and
    exit status 2; in a module imported as a library it is raised.
    """
    try:
        yield
    except ImportError as error:
        missing = _missing_extra(error, extra)
        if missing is None:
            raise
        if name == "__main__":
            fail(_script_prog(), str(missing))
        if missing is error:
            raise
        raise missing from None


def run_cli(main: Callable[[], int], extra: str | None = None) -> NoReturn:
    """``sys.exit(main())`` of a CLI run as ``python -m``, inside :func:`needs_extra` (a module
    imported on first use), and with a closed stdout ending it quietly (:data:`CLOSED_STDOUT`)
    instead of in a ``BrokenPipeError`` traceback."""
    try:
        with needs_extra("__main__", extra):
            try:
                status = main()
            finally:
                sys.stdout.flush()  # here, where a closed stdout can still be caught
    except BrokenPipeError:
        # Python flushes stdout again at exit: point it at /dev/null so that is silent too.
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        status = CLOSED_STDOUT
    sys.exit(status)


def _missing_extra(error: ImportError, extra: str | None) -> MissingExtra | None:
    if isinstance(error, MissingExtra):
        return error
    if not isinstance(error, ModuleNotFoundError) or not error.name or extra is None:
        return None
    top = error.name.partition(".")[0]
    return None if top in OWN_PACKAGES else MissingExtra(top, extra)


def _script_prog() -> str:
    """``python -m package.module`` of the running script (its parsers' ``prog``)."""
    spec = getattr(sys.modules.get("__main__"), "__spec__", None)
    if spec is None:
        return os.path.basename(sys.argv[0])
    return "python -m " + spec.name.removesuffix(".__main__")
