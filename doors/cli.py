"""Shared command-line conventions of the project's tools (doors, planning, learning, bench).

Every CLI error is one line on stderr, ``prog: error: what is wrong``, with exit status 2 and no
traceback; ``--help`` still prints the full usage.
"""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn


class ArgumentParser(argparse.ArgumentParser):
    """An ``argparse.ArgumentParser`` whose errors are a single line (no usage dump)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", argparse.ArgumentDefaultsHelpFormatter)
        super().__init__(*args, **kwargs)

    def error(self, message: str) -> NoReturn:
        self.fail(message)

    def fail(self, message: str) -> NoReturn:
        """Print ``prog: error: message`` on stderr and exit with status 2."""
        message = " ".join(str(message).split())  # one line, whatever the exception said
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        sys.exit(2)
