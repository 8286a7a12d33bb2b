"""docs/results/mechanisms/ cannot drift from its files: its tables are what bench.mechanisms
writes from the committed runs, the doors-only record and the deployments; its report's tables
are what learning.report redraws from its runs; and every number its README quotes is rendered
here from mechanisms.json."""

from __future__ import annotations

import json
from pathlib import Path

from bench.mechanisms import compare, markdown
from learning.report import load_results, write_report
from learning.report.adapt import load_adapt_section

ROOT = Path(__file__).resolve().parents[2]
SET = ROOT / "docs" / "results" / "mechanisms"
RECORD = ROOT / "docs" / "results" / "runs"


def committed() -> dict:
    return json.loads((SET / "mechanisms.json").read_text())


def tables(markdown_text: str) -> list[str]:
    return [line for line in markdown_text.splitlines() if line.startswith("|")]


def test_the_committed_tables_are_what_bench_mechanisms_redraws(monkeypatch):
    result = committed()
    files = [Path(d["file"]) for d in result["deployments"]]
    assert all(not f.is_absolute() for f in files)  # written from the repository's root
    monkeypatch.chdir(ROOT)
    redrawn = compare(
        Path(result["runs"]), [Path(d) for d in result["record"]], None, files, result["fraction"],
        result["images_per_door"], result["x"],
    )  # fmt: skip
    assert json.loads(json.dumps(redrawn)) == result
    assert markdown(redrawn) == (SET / "mechanisms.md").read_text()


def test_the_committed_report_is_what_learning_report_redraws(tmp_path):
    section, numbers = load_adapt_section(SET / "adapt", SET)
    write_report(load_results(SET / "runs"), tmp_path, adapt_section=section, adapt_summary=numbers)
    for part in ("", "door/", "slider/"):
        redrawn = (tmp_path / part / "report.md").read_text()
        assert tables(redrawn) and sorted(tables(redrawn)) == sorted(
            tables((SET / part / "report.md").read_text())
        )


def readme_quotes(r: dict) -> list[str]:
    """The README's sentences with numbers, rendered from ``mechanisms.json``."""
    m = r["models"]
    quotes = []
    for name in m:
        row = m[name]
        quotes.append(
            f"| {name} | {row['door'][0]:.3f} | {row['door'][1]:.3f} | {row['slider'][0]:.3f} "
            f"| {row['slider'][1]:.3f} |"
        )
    for q in r["questions"]:
        mean, low, high = q["interval"]
        quotes.append(f"{mean:+.3f} [{low:+.3f}, {high:+.3f}]")
    for d in r["deployments"]:
        for kind, row in d["by_kind"].items():
            quotes.append(
                f"| {d['model']} | {d['executor']} | {kind} | {100 * row['solved']:.1f} % "
                f"| {row['median_tries']:g} | {100 * row['first_primitive_match']:.1f} % |"
            )
    return quotes


def test_the_readme_quotes_the_sets_numbers():
    text = (SET / "README.md").read_text()
    missing = [q for q in readme_quotes(committed()) if q not in text]
    assert not missing, f"README.md does not quote these as mechanisms.json has them: {missing}"


def test_the_readme_quotes_the_cost_measurement():
    cost = json.loads((SET / "cost" / "mechanisms.json").read_text())["train_time"]
    text = " ".join((SET / "README.md").read_text().split())
    quote = (
        f"The mixed runs trained {cost['mixed_seconds']:.0f} s against "
        f"{cost['baseline_seconds']:.0f} s, **{cost['ratio']:.2f}×**"
    )
    assert quote in text


def test_a_changed_digit_in_the_readme_fails_the_quote_test():
    quote = readme_quotes(committed())[0]
    changed = quote.replace(quote[-4], "9" if quote[-4] != "9" else "8", 1)
    text = (SET / "README.md").read_text().replace(quote, changed)
    assert any(q not in text for q in readme_quotes(committed()))
