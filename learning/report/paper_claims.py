"""The paper's six claims, each measured on a grid of runs with the rule written next to it."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from learning.report.results import Grid, fmt, percent, seconds

PLATEAU_X = 4
"""Claim 2: the paper's SSNP stops improving after about 4 context actions."""
NS_FLAT_TOLERANCE = 0.01
"""Claim 3: NS counts as not adapting if its regret moves less than this between x=0 and 10."""
COMPARABLE_TOLERANCE = 0.02
"""Claim 4: regrets within this (or within their summed 95 % half-widths) are comparable."""


@dataclass(frozen=True)
class Claim:
    """One of the paper's claims, what was measured, the rule applied and the verdict."""

    number: int
    statement: str
    criterion: str
    measured: str
    verdict: str  # "holds", "fails" or "not measured"


def _verdict(checks: list[bool]) -> str:
    if not checks:
        return "not measured"
    return "holds" if all(checks) else "fails"


def claim_zero_shot_beats_np(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        s, n = g.curve("ssnp", f, "regret"), g.curve("np", f, "regret")
        if s and n:
            checks.append(bool(s.mean[0] < n.mean[0]))
            parts.append(f"{percent(f)}: SSNP {fmt(s, 0)} vs NP {fmt(n, 0)}")
    return Claim(
        1,
        "At x = 0, SSNP's regret is below NP's at every labeled fraction.",
        "mean regret at x = 0 over seeds, SSNP < NP at every fraction",
        "; ".join(parts) or "no SSNP/NP pair",
        _verdict(checks),
    )


def claim_ssnp_plateaus(g: Grid) -> Claim:
    checks, parts = [], []
    for f in [f for f in g.fractions if f <= 0.25 + 1e-9]:
        s, n = g.curve("ssnp", f, "regret"), g.curve("np", f, "regret")
        if not (s and n) or len(s.x) <= PLATEAU_X or len(n.x) <= PLATEAU_X:
            continue
        s_late, n_late = s.mean[PLATEAU_X] - s.mean[-1], n.mean[PLATEAU_X] - n.mean[-1]
        s_total = s.mean[0] - s.mean[-1]
        share = f"{100 * (s.mean[0] - s.mean[PLATEAU_X]) / s_total:.0f} %" if s_total > 0 else "n/a"
        checks.append(bool(n_late > 0 and n_late > s_late))
        parts.append(
            f"{percent(f)}: from x = {PLATEAU_X} to {s.x[-1]} SSNP improves by {s_late:.3f}, "
            f"NP by {n_late:.3f} (SSNP's share of its improvement reached by x = {PLATEAU_X}: "
            f"{share})"
        )
    return Claim(
        2,
        f"SSNP's regret stops improving after about {PLATEAU_X} actions at 10 % and 25 % "
        "labeled, while NP keeps improving.",
        f"at fractions <= 25 %: NP's regret drop from x = {PLATEAU_X} to 10 is positive and "
        "larger than SSNP's",
        "; ".join(parts) or "no SSNP/NP pair at <= 25 % with x > 4",
        _verdict(checks),
    )


def claim_ns_does_not_adapt(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        ns, s = g.curve("ns", f, "regret"), g.curve("ssnp", f, "regret")
        if ns:
            change = ns.mean[-1] - ns.mean[0]
            checks.append(bool(abs(change) <= NS_FLAT_TOLERANCE))
            contrast = f", SSNP {s.mean[-1] - s.mean[0]:+.3f}" if s else ""
            parts.append(f"{percent(f)}: NS regret x = 0 -> {ns.x[-1]}: {change:+.3f}{contrast}")
    return Claim(
        3,
        "NS does not adapt: its regret barely changes with the number of context actions.",
        f"NS's regret moves by at most {NS_FLAT_TOLERANCE} from x = 0 to 10, at every fraction",
        "; ".join(parts) or "no NS run",
        _verdict(checks),
    )


def claim_zero_shot_matches_ns(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        s, ns = g.curve("ssnp", f, "regret"), g.curve("ns", f, "regret")
        if s and ns:
            tolerance = max(COMPARABLE_TOLERANCE, s.ci[0] + ns.ci[0])
            checks.append(bool(s.mean[0] <= ns.mean[0] + tolerance))
            parts.append(f"{percent(f)}: SSNP {fmt(s, 0)} vs NS {fmt(ns, 0)}")
    return Claim(
        4,
        "At x = 0, SSNP is comparable to NS.",
        f"SSNP's x = 0 regret at most NS's + max({COMPARABLE_TOLERANCE}, summed 95 % "
        "half-widths) at every fraction",
        "; ".join(parts) or "no SSNP/NS pair",
        _verdict(checks),
    )


def claim_more_images_help(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        found = {m: g.curve("ssnp", f, "rmse", m) for m in g.ablation_images}
        curves = {m: c for m, c in found.items() if c is not None}
        if len(curves) >= 2:
            lo, hi = min(curves), max(curves)
            checks.append(bool(curves[hi].mean[0] < curves[lo].mean[0]))
            seq = ", ".join(f"m={m}: {c.mean[0]:.4f}" for m, c in curves.items())
            parts.append(f"{percent(f)}: RMSE at x = 0 [m] {seq}")
    return Claim(
        5,
        "More images per door lower the RMSE, even with few labels.",
        "SSNP's RMSE at x = 0 with the most images per door below that with the fewest, at "
        "every fraction",
        "; ".join(parts) or "no images-per-door ablation",
        _verdict(checks),
    )


def claim_ssnp_trains_faster(g: Grid) -> Claim:
    checks, parts = [], []
    for f in g.fractions:
        s, ns = g.runs("ssnp", f), g.runs("ns", f)
        if s and ns:
            s_t = float(np.mean([r.train_seconds for r in s]))
            ns_t = float(np.mean([r.train_seconds for r in ns]))
            checks.append(bool(s_t < ns_t))
            parts.append(
                f"{percent(f)}: SSNP {seconds(s_t)} s vs NS pretrain + finetune {seconds(ns_t)} s"
            )
    return Claim(
        6,
        "SSNP trains faster than NS pretraining plus finetuning.",
        "mean training wall time over seeds, SSNP < NS (both phases) at every fraction",
        "; ".join(parts) or "no SSNP/NS pair",
        _verdict(checks),
    )


CLAIMS: tuple[Callable[[Grid], Claim], ...] = (
    claim_zero_shot_beats_np,
    claim_ssnp_plateaus,
    claim_ns_does_not_adapt,
    claim_zero_shot_matches_ns,
    claim_more_images_help,
    claim_ssnp_trains_faster,
)


def claims(g: Grid) -> list[Claim]:
    """The six claims of the paper, evaluated on the grid."""
    return [make(g) for make in CLAIMS]
