"""bench.mechanisms: a mixed grid's regret per kind beside the doors-only record, the doors'
cost per seed, the per-kind questions, the training-time ratio and the deployments."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "learning"))
from learning_fakes import fake_metrics, fake_summary  # noqa: E402

from bench.mechanisms import compare, main  # noqa: E402
from doors.atomic import write_json  # noqa: E402

KINDS = ["door", "slider"] * 5


def _write_run(
    runs: Path, model: str, seed: int, door_shift: float, slider_shift: float, mixed: bool
):
    m = fake_metrics(model, 0.1, seed, 10)
    s = fake_summary(model, 0.1, seed)
    if mixed:
        shift = np.array([door_shift if k == "door" else slider_shift for k in KINDS])[:, None]
        m["regret_doors"] = (np.asarray(m["regret"])[None] + shift).tolist()
        m["rmse_doors"] = (np.asarray(m["rmse"])[None] + shift).tolist()
        m["kinds"] = KINDS
        m["by_kind"] = {
            k: {"regret_optimum": m["regret_optimum"], "regret_optimum_ci": m["regret_optimum_ci"]}
            for k in ("door", "slider")
        }
        s = {**s, "train_seconds": 2 * s["train_seconds"]} if "pretrain_seconds" not in s else s
    name = f"{model}_k0.1_s{seed}_m10"
    write_json(runs / name / "metrics.json", m)
    write_json(runs / name / "summary.json", s)


@pytest.fixture
def grids(tmp_path):
    mixed, record = tmp_path / "mixed", tmp_path / "record"
    for seed in (0, 1, 2):
        for model, slider in (("ssnp", 0.02 * seed), ("np", 0.5), ("oracle", -0.01)):
            _write_run(mixed, model, seed, 0.01 * seed, slider, mixed=True)
            _write_run(record, model, seed, 0.0, 0.0, mixed=False)
        _write_run(mixed, "ssnp-geo", seed, 0.0, 0.04 + 0.001 * seed, mixed=True)
    adapt = tmp_path / "adapt.json"
    by_kind = {
        k: {"ucb": {"solved_fraction": 1.0, "interactions_median": 2.0 + i,
                    "first_primitive_match": 0.99, "n_doors": 5}}
        for i, k in enumerate(("door", "slider"))
    }  # fmt: skip
    adapt.write_text(json.dumps({"model": "ssnp-geo", "executor": "pybullet", "by_kind": by_kind}))
    return mixed, record, adapt


def test_each_kind_is_judged_and_the_doors_cost_is_per_seed(grids):
    mixed, record, adapt = grids
    result = compare(mixed, [record], None, [adapt])
    assert result["kinds"] == ["door", "slider"] and list(result["models"]) == [
        "ssnp", "np", "oracle", "ssnp-geo",
    ]  # fmt: skip
    ssnp = result["models"]["ssnp"]
    base0 = fake_metrics("ssnp", 0.1, 1, 10)["regret"][0]  # the mean over seeds 0..2 is seed 1's
    assert ssnp["door"][0] == pytest.approx(base0 + 0.01)
    assert ssnp["slider"][0] == pytest.approx(base0 + 0.02)
    assert ssnp["record"][0] == pytest.approx(base0)
    assert ssnp["door_minus_record"]["2"] == pytest.approx([0.02, 0.02])
    # np's sliders are 0.5 worse than the ssnp's (its fake curve is higher too): claim 1 holds
    claims = [q for q in result["questions"] if q["question"].startswith("ssnp below np")]
    assert [q["verdict"] for q in claims] == ["holds", "holds"]
    # ssnp-geo's fake curve is 0.04 above the oracle's at x = 0: on the sliders (0.05 worse
    # still) beyond the 0.03 margin at every seed; on the doors, where the oracle's runs are
    # 0.01 worse per seed, 0.01, 0 and -0.01 beyond it, which three seeds cannot settle
    geo = {q["kind"]: q for q in result["questions"] if q["question"].startswith("ssnp-geo")}
    assert geo["slider"]["verdict"] == "fails"
    assert geo["door"]["verdict"] == "not resolved with 3 seeds"
    assert geo["door"]["interval"][0] == pytest.approx(0.0, abs=1e-9)
    # the SSNP, NP and oracle trained twice as long on the mixed store
    assert result["train_time"]["ratio"] == pytest.approx(2.0)
    assert result["deployments"][0]["by_kind"]["slider"]["median_tries"] == 3.0


def test_the_cli_writes_its_tables_and_figure_and_refuses_a_doors_only_grid(
    grids, tmp_path, capsys
):
    mixed, record, adapt = grids
    out = tmp_path / "out"
    assert main(["--runs", str(mixed), "--record", str(record), "--adapt", str(adapt),
                 "--out", str(out)]) == 0  # fmt: skip
    text = (out / "mechanisms.md").read_text()
    assert (
        "| SSNP-geo | 0, 1, 2 |" in text
        and "| ssnp-geo | pybullet | slider | 5 | 100.0 % | 3 |" in text
    )
    assert (out / "mechanisms.png").stat().st_size > 0 and (out / "mechanisms.json").is_file()
    capsys.readouterr()
    assert main(["--runs", str(record), "--record", str(record), "--out", str(out)]) == 2
    assert capsys.readouterr().err == (
        f"python -m bench.mechanisms: error: the runs in {record} were evaluated on a store of "
        "doors alone\n"
    )
