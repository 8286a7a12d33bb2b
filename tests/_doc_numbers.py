"""What the documents' number tests share (tests/learning/test_readme_numbers.py and the tests
of each document that quotes results): the numbers of a document's prose, and which of them the
phrases rendered from files hold.

A document's test renders the phrases it states from the files they come from (a result set's
JSON, the code's defaults) and calls :func:`unchecked`: every phrase must be in the document
as rendered, and every number of the document's prose must lie inside one of them, or inside a
sentence that says it is exploratory and names its command (an inline ``python -m ...`` or
``make ...``). Code blocks, inline code, link targets, addresses and dates are not prose.
"""

from __future__ import annotations

import glob
import importlib.util
import json
import re
import subprocess
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "docs" / "results"
NUMBER = re.compile(r"(?<![\w.\-])\d+(?:[.,]\d+)*(?!\w)")
COMMAND = "COMMAND"
"""What an inline command (``python -m ...``, ``make ...``) reads as in :func:`prose`."""
_COMMANDS = re.compile(r"`(?:\.venv/bin/)?(?:python -m |python |make |git )[^`]*`")


def prose(text: str) -> str:
    """The text with what is not prose blanked (an inline command becomes :data:`COMMAND`),
    its whitespace collapsed: a quote may wrap."""
    text = _COMMANDS.sub(lambda m: COMMAND.ljust(len(m.group())), text)
    for pattern in (r"```.*?```", r"`[^`]*`", r"\]\([^)]*\)", r"https?://\S+", r"\d{4}-\d\d-\d\d"):
        text = re.sub(pattern, lambda m: " " * len(m.group()), text, flags=re.S)
    return " ".join(text.split())


def bounded(text: str) -> str:
    """The text with each table row and heading ending a sentence: an exploratory cell then
    holds its own row, not the table and the paragraph before it (a document's test applies it
    before :func:`unchecked` where its tables mix measured and exploratory rows). A table whose
    caption (the paragraph above it, code blocks aside) says it is exploratory, names its
    command and runs on into the table (ends with a colon) is that caption's sentence, up to its
    last row."""
    lines = text.split("\n")
    for start, stop in _tables(lines):
        ends = [stop - 1] if _holds_table(lines, start) else range(start, stop)
        for i in ends:
            lines[i] = lines[i].rstrip() + "."
    return "\n".join(re.sub(r"^(\s*#.*\S)\s*$", r"\1.", line) for line in lines)


def _tables(lines: list[str]) -> list[tuple[int, int]]:
    """The (first, past the last) line of each table."""
    found, i = [], 0
    while i < len(lines):
        if lines[i].lstrip().startswith("|"):
            start = i
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                i += 1
            found.append((start, i))
        i += 1
    return found


def _holds_table(lines: list[str], start: int) -> bool:
    """Whether the caption above the table starting at ``start`` holds it (:func:`bounded`)."""
    i, fenced = start - 1, False
    while i >= 0 and (fenced or not lines[i].strip() or lines[i].startswith("```")):
        fenced ^= lines[i].startswith("```")
        i -= 1
    paragraph = []
    while i >= 0 and lines[i].strip() and not lines[i].lstrip().startswith(("|", "#", "```")):
        paragraph.insert(0, lines[i])
        i -= 1
    caption = " ".join(paragraph)
    return (
        caption.rstrip().endswith(":")
        and "exploratory" in caption
        and bool(_COMMANDS.search(caption))
    )


def load(path: str) -> Any:
    """A committed result file under docs/results/, parsed."""
    return json.loads((RESULTS / path).read_text())


def at_commit(commit: str, path: str) -> str:
    """A file as ``commit`` holds it (the docs cite earlier records as ``c962afa:docs/...``);
    the test is skipped, saying why, in a checkout without that commit (a shallow clone)."""
    shown = subprocess.run(
        ["git", "show", f"{commit}:{path}"], cwd=ROOT, capture_output=True, text=True
    )
    if shown.returncode != 0:
        pytest.skip(f"needs {commit} in the checkout's history: {shown.stderr.strip()}")
    return shown.stdout


def paths(pattern: str) -> list[str]:
    """The files under docs/results/ that ``pattern`` matches (at least one), relative to it."""
    found = sorted(str(Path(p).relative_to(RESULTS)) for p in glob.glob(str(RESULTS / pattern)))
    assert found, pattern
    return found


def span(values: Iterable[float], digits: int) -> str:
    """``0.24–0.31``: the least and the greatest of ``values`` at ``digits`` decimals."""
    values = list(values)
    return f"{min(values):.{digits}f}–{max(values):.{digits}f}"


def and_list(items: Iterable[Any]) -> str:
    """``1, 3 and 5``."""
    words = [str(item) for item in items]
    return ", ".join(words[:-1]) + f" and {words[-1]}" if len(words) > 1 else words[0]


def percent(fraction: float) -> str:
    """``80.5 %``, ``100 %``: a share as the documents write it."""
    return f"{100 * fraction:.1f}".removesuffix(".0") + " %"


def pct(fraction: float) -> str:
    """``10 %``, ``2.5 %``: a labeled fraction as the documents write it."""
    return f"{100 * fraction:g} %"


def signed(value: float, digits: int = 3) -> str:
    """``−0.335``, ``+0.016``: a difference with its sign, the minus as the prose writes it."""
    return f"{value:+.{digits}f}".replace("-", "−")


def unchecked(text: str, phrases: Iterable[str]) -> tuple[list[str], list[str]]:
    """The phrases the text lacks, and the numbers of its prose that no phrase holds (each with
    the text around it)."""
    body = prose(text)
    covered = [False] * len(body)
    missing = []
    for phrase in phrases:
        quote = prose(phrase)
        starts = [m.start() for m in re.finditer(re.escape(quote), body)] if quote else []
        if not starts:
            missing.append(phrase)
        for start in starts:
            covered[start : start + len(quote)] = [True] * len(quote)
    for sentence in re.finditer(r"(?:^|(?<=\. ))[^ ].*?(?:\.(?= )|$)", body):
        if "exploratory" in sentence.group() and COMMAND in sentence.group():
            covered[sentence.start() : sentence.end()] = [True] * len(sentence.group())
    loose = [
        repr(body[max(0, m.start() - 30) : m.end() + 10])
        for m in NUMBER.finditer(body)
        if not all(covered[m.start() : m.end()])
    ]
    return missing, loose


def assert_rendered(text: str, phrases: Iterable[str]) -> None:
    """The text states every phrase as rendered, and no number outside them (each document's
    main test)."""
    missing, loose = unchecked(text, phrases)
    assert not missing, f"the document does not state these as their files give them: {missing}"
    assert not loose, f"the document states numbers no test renders: {loose}"


def assert_change_fails(
    text: str,
    before: str,
    after: str,
    phrases: Iterable[str],
    prepare: Callable[[str], str] = lambda text: text,
) -> None:
    """Changing ``before`` to ``after`` in the text (``prepare``d as the document's test reads
    it) leaves a phrase missing or a number loose: a document's test of its test."""
    assert before in text, before
    assert unchecked(prepare(text.replace(before, after, 1)), phrases) != ([], [])


def sibling(folder: str, name: str) -> ModuleType:
    """The test module tests/FOLDER/NAME.py (``test_committed_results``, whose renderers a
    document's test reuses), loaded once by its path: tests/docs/ is not on its import path."""
    if name not in sys.modules:
        spec = importlib.util.spec_from_file_location(name, ROOT / "tests" / folder / f"{name}.py")
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return sys.modules[name]
