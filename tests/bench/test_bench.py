"""Smoke tests of the benchmark harness at tiny sizes: it runs, records and keeps the report."""

import json
import time
from pathlib import Path

import pytest

from bench.__main__ import main, run
from bench._measure import in_fresh_process, median_seconds
from bench._report import BEGIN, END, replace_generated
from bench._stages import TINY
from bench.errors import FreshProcessError

CHEAP = ["urdf", "kinematics", "rewards", "render"]


def _check_stage(stage: dict) -> None:
    """A stage either ran and measured finite, positive figures, or says why it was skipped."""
    if stage["skipped"]:
        assert "not importable" in stage["skipped"] or "EGL" in stage["skipped"]
        assert stage["figures"] == []
        return
    assert stage["figures"]
    for figure in stage["figures"]:
        assert figure["value"] is not None and figure["value"] > 0, figure


def test_cheap_stages_write_the_record_and_keep_hand_written_sections(tmp_path):
    out, markdown = tmp_path / "bench.json", tmp_path / "benchmarks.md"
    markdown.write_text(f"# Benchmarks\n\nHand-written intro.\n\n{BEGIN}\nold\n{END}\n\n## Notes\n")
    run(CHEAP, TINY, "tiny", out, markdown, "python -m bench (test)")
    record = json.loads(out.read_text())
    assert list(record["stages"]) == CHEAP
    for stage in record["stages"].values():
        _check_stage(stage)
    assert record["machine"]["cpu_count"] >= 1 and "numpy" in record["machine"]["libraries"]
    text = markdown.read_text()
    assert text.startswith("# Benchmarks\n\nHand-written intro.") and text.endswith("## Notes\n")
    assert "old" not in text and "### URDF generation" in text and "| URDFs generated |" in text
    rewards = {f["name"]: f for f in record["stages"]["rewards"]["figures"]}
    assert rewards["rewards / PyBullet"]["unit"] == "×"


def test_only_reruns_some_stages_and_keeps_the_others(tmp_path):
    out, markdown = tmp_path / "bench.json", tmp_path / "benchmarks.md"
    run(["urdf", "kinematics"], TINY, "tiny", out, markdown, "first")
    first = json.loads(out.read_text())["stages"]["kinematics"]
    run(["urdf"], TINY, "tiny", out, markdown, "second")
    record = json.loads(out.read_text())
    assert list(record["stages"]) == ["urdf", "kinematics"]
    assert record["stages"]["kinematics"] == first
    assert markdown.read_text().count(BEGIN) == 1


@pytest.mark.slow
def test_generate_and_training_stages_in_fresh_processes(tmp_path):
    out, markdown = tmp_path / "bench.json", tmp_path / "benchmarks.md"
    record = run(["generate", "training"], TINY, "tiny", out, markdown, "test")
    for stage in record["stages"].values():
        _check_stage(stage)
    if not record["stages"]["generate"]["skipped"]:
        names = [f["name"] for f in record["stages"]["generate"]["figures"]]
        assert "2 workers / 1 worker" in names and "generator peak RSS, 1 worker" in names


def test_replace_generated_appends_when_there_are_no_markers():
    assert replace_generated("# Title\n", "GEN") == "# Title\n\nGEN\n"
    assert replace_generated(f"a\n{BEGIN}\nx\n{END}\nb\n", "GEN") == "a\nGEN\nb\n"


def test_fresh_process_returns_the_value_its_memory_and_its_errors():
    result = in_fresh_process(max, 3, 5)
    assert result.value == 5 and result.peak_mib > 5  # at least an interpreter
    with pytest.raises(FreshProcessError, match="ValueError: invalid literal"):
        in_fresh_process(int, "x")


def test_median_seconds_is_the_median():
    calls = []
    durations = iter([0.0, 0.03, 0.0, 0.01])  # warm-up, then three measured calls

    def work() -> None:
        calls.append(1)
        time.sleep(next(durations))

    assert 0.0 <= median_seconds(work, 3) < 0.02
    assert len(calls) == 4


@pytest.mark.parametrize(
    "args, message",
    [
        (["--only", "nope"], "unknown stage nope"),
        (["--out", "/no/such/dir/b.json"], "does not exist"),
    ],
)
def test_cli_bad_input_is_one_line_and_status_2(args, message, cli_error):
    assert message in cli_error(main, args)


def test_out_alone_keeps_the_tracked_report_untouched():
    from bench.__main__ import output_paths

    assert output_paths(None, None) == (Path("docs/benchmarks.json"), Path("docs/benchmarks.md"))
    assert output_paths("/tmp/b.json", None) == (Path("/tmp/b.json"), Path("/tmp/b.md"))
    assert output_paths("/tmp/b.json", "r.md") == (Path("/tmp/b.json"), Path("r.md"))


def test_the_env_stage_measures_tries_and_a_resets_cost(tmp_path):
    record = run(["env"], TINY, "tiny", tmp_path / "b.json", tmp_path / "b.md", "test")
    _check_stage(record["stages"]["env"])
