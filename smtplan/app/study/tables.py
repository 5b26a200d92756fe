"""A study's files, made from its runs' records: ``runs.csv`` (one row per run),
``timings.csv``, ``summary.csv`` (one row per cell), ``tests.csv`` (paired comparisons of the
norm modes) and the table of the summary in Markdown.

Everything but ``timings.csv`` is a function of the runs' inputs alone, written in run order
with fixed number formats, so it is the same byte for byte whatever pool, number of workers
or order of completion made it; what varies from run to run (planning latencies, wall time)
is in ``timings.csv`` only.

Cells are the combinations of the axes that are not replicates (``[stats] replicates``,
``seed`` by default); the runs of a cell are its replicates and situations.  Proportions
(success, someone woken) get Wilson intervals, medians (time to success, violated time) seeded
bootstrap intervals, and counts their means.  Where one situation runs under several norm
modes (the same situation, the same replicate, the other axes equal) the modes are compared
pairwise on the same situations: McNemar's test for success and for someone woken,
Wilcoxon's signed-rank test for the time to success and the violated time, the p-values of
the whole file Holm-corrected.
"""

from __future__ import annotations

import csv
import io
import itertools
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from smtplan.app.study import stats
from smtplan.app.study.spec import Study, label

__all__ = [
    "Cell",
    "Row",
    "paired_tests",
    "row_of",
    "summarise",
    "table_markdown",
    "write_csv",
]

#: the outcome columns of runs.csv, after the axes (``time_to.*`` and ``time_to_success_ms``
#: are added where the study has them)
OUTCOMES = (
    "success",
    "violations",
    "violation_weight",
    "violation_ms",
    "woken",
    "replans",
    "solves",
    "sim_time_ms",
    "dispatched",
    "error",
)
TIMINGS = ("run", "solve_ms_median", "solve_ms_p95", "wall_seconds")


@dataclass(frozen=True)
class Row:
    """One run: its index, situation, settings (labels, in column order) and record."""

    index: int
    situation: int | None
    labels: tuple[tuple[str, str], ...]
    record: dict[str, Any]

    @property
    def ok(self) -> bool:
        return self.record.get("outcome") is not None

    def value(self, key: str) -> str:
        return dict(self.labels)[key]

    def outcome(self, key: str) -> Any:
        out = self.record.get("outcome") or {}
        return out.get(key)


def row_of(
    index: int,
    situation: int | None,
    values: Sequence[tuple[str, Any]],
    names: dict[str, dict[str, str]],
    record: dict[str, Any],
) -> Row:
    """The row of a run: ``names`` maps an axis's values (as JSON text) to their labels."""
    labels = []
    for key, value in values:
        text = label(value)
        labels.append((key, names.get(key, {}).get(text, text)))
    return Row(index, situation, tuple(labels), record)


def _num(x: Any) -> str:
    """A number as the files write it: integers as they are, others to 6 significant digits."""
    if x is None:
        return ""
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    return f"{x:.6g}"


def _csv(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(header)
    w.writerows(rows)
    return buf.getvalue()


def write_csv(path: Path, header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
    path.write_text(_csv(header, rows), encoding="utf-8")


def goal_columns(rows: Sequence[Row]) -> list[str]:
    """``time_to.GOAL`` for every goal met in some run, sorted."""
    names = sorted({g for r in rows if r.ok for g in (r.outcome("goals") or {})})
    return [f"time_to.{g}" for g in names]


def runs_table(study: Study, rows: Sequence[Row]) -> tuple[list[str], list[list[str]]]:
    """The header and rows of ``runs.csv``."""
    keys = [k for k, _ in rows[0].labels] if rows else []
    goals = goal_columns(rows)
    success = ["time_to_success_ms"]
    head = ["run", *(["situation"] if study.situations else []), *keys]
    header = [*head, "success", *success, *goals, *OUTCOMES[1:]]
    out = []
    for r in rows:
        line = [str(r.index), *([str(r.situation)] if study.situations else [])]
        line += [v for _, v in r.labels]
        if r.ok:
            o = r.record["outcome"]
            line += [_num(o["success"])]
            line += [_num(o["time_to_success_ms"])] if success else []
            line += [_num(o["goals"].get(g.removeprefix("time_to."))) for g in goals]
            line += [_num(o[k]) for k in OUTCOMES[1:-2]]
            line += [";".join(o["dispatched"]), ""]
        else:
            line += [""] * (1 + len(success) + len(goals) + len(OUTCOMES) - 3)
            line += ["", r.record.get("error") or ""]
        out.append(line)
    return header, out


def timings_table(rows: Sequence[Row]) -> list[list[str]]:
    """The rows of ``timings.csv``."""
    return [
        [str(r.index)] + [_num(r.record.get("timing", {}).get(k)) for k in TIMINGS[1:]]
        for r in rows
    ]


@dataclass(frozen=True)
class Estimate:
    """A value and its interval (None: nothing to estimate)."""

    value: float | None
    low: float | None = None
    high: float | None = None


@dataclass(frozen=True)
class Cell:
    """One cell of a study: its axis values and what its runs measured."""

    labels: tuple[tuple[str, str], ...]
    runs: int
    failed: int
    success: Estimate
    woken: Estimate
    time_to_success_ms: Estimate
    violation_ms: Estimate
    means: dict[str, float | None] = field(default_factory=dict)
    iqr: dict[str, tuple[float, float] | None] = field(default_factory=dict)

    @property
    def name(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.labels) or "all runs"


_MEANS = ("violations", "violation_weight", "violation_ms", "woken", "replans")


def _cell_of(study: Study, row: Row) -> tuple[tuple[str, str], ...]:
    cell = set(study.cell_axes)
    return tuple((k, v) for k, v in row.labels if k in cell)


def summarise(study: Study, rows: Sequence[Row]) -> list[Cell]:
    """Every cell, in the order of the axes' product."""
    groups: dict[tuple[tuple[str, str], ...], list[Row]] = {}
    for r in rows:
        groups.setdefault(_cell_of(study, r), []).append(r)
    conf, boot = study.stats.confidence, study.stats.bootstrap
    cells = []
    for n, (labels, rs) in enumerate(groups.items()):
        ok = [r for r in rs if r.ok]
        wins = sum(1 for r in ok if r.outcome("success"))
        woke = sum(1 for r in ok if (r.outcome("woken") or 0) > 0)
        estimates = []
        iqr: dict[str, tuple[float, float] | None] = {}
        for m, key in enumerate(("time_to_success_ms", "violation_ms")):
            values = [r.outcome(key) for r in ok if r.outcome(key) is not None]
            if values:
                med, q1, q3 = stats.median_iqr(values)
                lo, hi = stats.bootstrap_median(
                    values, confidence=conf, resamples=boot, seed=study.stats.seed + 7919 * n + m
                )
                estimates.append(Estimate(med, lo, hi))
                iqr[key] = (q1, q3)
            else:
                estimates.append(Estimate(None))
                iqr[key] = None
        means = {k: (sum(r.outcome(k) for r in ok) / len(ok)) if ok else None for k in _MEANS}
        cells.append(
            Cell(
                labels=labels,
                runs=len(rs),
                failed=len(rs) - len(ok),
                success=Estimate(
                    wins / len(ok) if ok else None, *stats.wilson(wins, len(ok), conf)
                ),
                woken=Estimate(woke / len(ok) if ok else None, *stats.wilson(woke, len(ok), conf)),
                time_to_success_ms=estimates[0],
                violation_ms=estimates[1],
                means=means,
                iqr=iqr,
            )
        )
    return cells


SUMMARY_HEADER = (
    "runs",
    "failed",
    "success_rate",
    "success_low",
    "success_high",
    "woken_rate",
    "woken_low",
    "woken_high",
    "time_to_success_ms_median",
    "time_to_success_ms_q1",
    "time_to_success_ms_q3",
    "time_to_success_ms_low",
    "time_to_success_ms_high",
    "violation_ms_median",
    "violation_ms_q1",
    "violation_ms_q3",
    "violation_ms_low",
    "violation_ms_high",
    *(f"{k}_mean" for k in _MEANS),
)


def summary_table(study: Study, cells: Sequence[Cell]) -> tuple[list[str], list[list[str]]]:
    """The header and rows of ``summary.csv``."""
    header = [*study.cell_axes, *SUMMARY_HEADER]
    out = []
    for c in cells:
        line = [v for _, v in c.labels] + [str(c.runs), str(c.failed)]
        for e in (c.success, c.woken):
            line += [_num(e.value), _num(e.low), _num(e.high)]
        for key, e in (
            ("time_to_success_ms", c.time_to_success_ms),
            ("violation_ms", c.violation_ms),
        ):
            q = c.iqr.get(key)
            line += [
                _num(e.value),
                _num(q[0] if q else None),
                _num(q[1] if q else None),
                _num(e.low),
                _num(e.high),
            ]
        line += [_num(c.means[k]) for k in _MEANS]
        out.append(line)
    return header, out


TESTS_HEADER = (
    "a",
    "b",
    "outcome",
    "test",
    "pairs",
    "a_value",
    "b_value",
    "difference",
    "a_only",
    "b_only",
    "statistic",
    "p_value",
    "p_holm",
)


@dataclass(frozen=True)
class PairedTest:
    """One comparison of two norm modes on the same situations."""

    group: tuple[tuple[str, str], ...]
    a: str
    b: str
    outcome: str
    test: str
    pairs: int
    a_value: float | None
    b_value: float | None
    difference: float | None
    a_only: int | None = None
    b_only: int | None = None
    statistic: float | None = None
    p_value: float | None = None
    p_holm: float | None = None
    differences: tuple[float, ...] = ()


def paired_tests(study: Study, rows: Sequence[Row]) -> list[PairedTest]:
    """The paired comparisons of the norm modes (see the module docstring), Holm-corrected."""
    modes = next((a.labels for a in study.axes if a.key == "norms"), ())
    if len(modes) < 2:
        return []
    group_keys = [k for k in study.cell_axes if k != "norms"]
    # a pair is the same situation and the same values of every axis but norms
    by: dict[tuple[Any, ...], dict[str, dict[tuple[Any, ...], Row]]] = {}
    for r in rows:
        if not r.ok:
            continue
        values = dict(r.labels)
        group = tuple((k, values[k]) for k in group_keys)
        ident = (
            r.situation,
            *((k, v) for k, v in r.labels if k not in group_keys and k != "norms"),
        )
        by.setdefault(group, {}).setdefault(values["norms"], {})[ident] = r
    out: list[PairedTest] = []
    wilcoxon = stats.scipy_available()
    for group, per_mode in by.items():
        for a, b in itertools.combinations(modes, 2):
            ra, rb = per_mode.get(a, {}), per_mode.get(b, {})
            common = [k for k in ra if k in rb]
            for outcome in ("success", "woken"):
                xa = [_yes(ra[k], outcome) for k in common]
                xb = [_yes(rb[k], outcome) for k in common]
                a_only, b_only, p = stats.mcnemar(xa, xb)
                va = sum(xa) / len(xa) if xa else None
                vb = sum(xb) / len(xb) if xb else None
                out.append(
                    PairedTest(
                        group,
                        a,
                        b,
                        outcome,
                        "mcnemar",
                        len(common),
                        va,
                        vb,
                        (vb - va) if va is not None and vb is not None else None,
                        a_only,
                        b_only,
                        None,
                        p if common else None,
                    )
                )
            if not wilcoxon:
                continue
            for outcome in ("time_to_success_ms", "violation_ms"):
                pairs = [
                    (ra[k].outcome(outcome), rb[k].outcome(outcome))
                    for k in common
                    if ra[k].outcome(outcome) is not None and rb[k].outcome(outcome) is not None
                ]
                if not pairs:
                    out.append(PairedTest(group, a, b, outcome, "wilcoxon", 0, None, None, None))
                    continue
                xs, ys = [p[0] for p in pairs], [p[1] for p in pairs]
                statistic, p = stats.wilcoxon(xs, ys)
                diffs = tuple(float(y - x) for x, y in pairs)
                out.append(
                    PairedTest(
                        group,
                        a,
                        b,
                        outcome,
                        "wilcoxon",
                        len(pairs),
                        stats.median_iqr(xs)[0],
                        stats.median_iqr(ys)[0],
                        stats.median_iqr(diffs)[0],
                        None,
                        None,
                        statistic,
                        p,
                        differences=diffs,
                    )
                )
    tested = [i for i, t in enumerate(out) if t.p_value is not None]
    adjusted = stats.holm([out[i].p_value for i in tested])  # type: ignore[misc]
    from dataclasses import replace

    for i, p in zip(tested, adjusted, strict=True):
        out[i] = replace(out[i], p_holm=p)
    return out


def _yes(r: Row, outcome: str) -> bool:
    v = r.outcome(outcome)
    return bool(v) if outcome == "success" else (v or 0) > 0


def tests_table(study: Study, tests: Sequence[PairedTest]) -> tuple[list[str], list[list[str]]]:
    """The header and rows of ``tests.csv``."""
    group_keys = [k for k in study.cell_axes if k != "norms"]
    header = [*group_keys, *TESTS_HEADER]
    out = []
    for t in tests:
        out.append(
            [v for _, v in t.group]
            + [t.a, t.b, t.outcome, t.test, str(t.pairs)]
            + [
                _num(x)
                for x in (
                    t.a_value,
                    t.b_value,
                    t.difference,
                    t.a_only,
                    t.b_only,
                    t.statistic,
                    t.p_value,
                    t.p_holm,
                )
            ]
        )
    return header, out


def _pct(e: Estimate) -> str:
    if e.value is None:
        return "-"
    return f"{100 * e.value:.1f} % [{100 * (e.low or 0):.1f}, {100 * (e.high or 0):.1f}]"


def _seconds(e: Estimate) -> str:
    if e.value is None:
        return "-"
    return f"{e.value / 1000:.1f} s [{(e.low or 0) / 1000:.1f}, {(e.high or 0) / 1000:.1f}]"


def _mean(x: float | None, scale: float = 1.0) -> str:
    return "-" if x is None else f"{x / scale:.2f}"


def table_markdown(study: Study, cells: Sequence[Cell]) -> str:
    """The summary as a Markdown table (intervals in brackets, at the study's confidence)."""
    axes = list(study.cell_axes)
    header = [
        *axes,
        "runs",
        "success",
        "time to success (median)",
        "violations / run",
        "violated s / run",
        "someone woken",
        "replans / run",
    ]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for c in cells:
        runs = f"{c.runs}" + (f" ({c.failed} failed)" if c.failed else "")
        cols = [v for _, v in c.labels] + [
            runs,
            _pct(c.success),
            _seconds(c.time_to_success_ms),
            _mean(c.means["violations"]),
            _mean(c.means["violation_ms"], 1000.0),
            _pct(c.woken),
            _mean(c.means["replans"]),
        ]
        lines.append("| " + " | ".join(cols) + " |")
    return "\n".join(lines)
