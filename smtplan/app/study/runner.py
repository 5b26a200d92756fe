"""Run a study (``smtplan study``): expand it into runs, run them, write its files.

:func:`expand` turns a :class:`~smtplan.app.study.spec.Study` into its tasks, in a fixed
order: for each situation of ``[random]`` (drawn from its seed, setting by setting, in file
order), every cell of ``[axes]`` (the full product in the order the axes are written, or the
seeded sample of it).  :func:`run_study` runs the tasks that are not cached yet on the chosen
pool (:mod:`~smtplan.app.study.pools`), caching each result as it comes
(:mod:`~smtplan.app.study.cache`), then writes, in ``out``:

* ``runs.csv`` (and ``runs.parquet`` where pyarrow is installed): one row per run;
* ``timings.csv``: each run's planning latencies (median, p95) and wall time;
* ``summary.csv``: one row per cell, with intervals; ``tests.csv``: the paired comparisons;
* ``table.md``: the summary as a table;
* ``study.png`` and ``study_paired.png`` (each also as PDF and SVG).

See :mod:`~smtplan.app.study.tables` for what each holds.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import numpy as np

from smtplan.app.progress import Progress
from smtplan.app.study import tables
from smtplan.app.study.cache import ResultCache, code_digest, inputs_digest, task_key
from smtplan.app.study.execute import Job, Task
from smtplan.app.study.pools import Pool, default_pool, run_tasks
from smtplan.app.study.spec import Draw, Study, label
from smtplan.core.errors import SmtPlanError

__all__ = ["StudyResult", "expand", "figure_data", "run_study"]


@dataclass
class StudyResult:
    """What a study did: its rows and cells, the tests, where the files are, and how it ran
    (``ran``: runs executed now, ``cached``: taken from an earlier run's cache)."""

    study: Study
    out: Path
    rows: list[tables.Row]
    cells: list[tables.Cell]
    tests: list[tables.PairedTest]
    ran: int = 0
    cached: int = 0
    workers: int = 0
    pool: str = ""
    seconds: float = 0.0
    files: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    @property
    def failed(self) -> int:
        return sum(1 for r in self.rows if not r.ok)

    def line(self) -> str:
        """The line ``smtplan study`` ends with."""
        n = len(self.rows)
        if not self.ran:
            return (
                f"{self.study.name}: {n} runs, all from the cache ({self.failed} failed); "
                f"results in {self.out}"
            )
        where = f"{self.pool}, {self.workers} worker{'s' if self.workers != 1 else ''}"
        return (
            f"{self.study.name}: {n} runs ({self.ran} run now, {self.cached} from the cache, "
            f"{self.failed} failed) in {self.seconds:.1f} s on {where}; results in {self.out}"
        )


def _draw(d: Draw, rng: np.random.Generator) -> Any:
    u = float(rng.random()) if d.p is not None else 0.0
    if d.kind == "integers":
        v: Any = int(rng.integers(d.args[0], d.args[1] + 1))
    elif d.kind == "uniform":
        v = float(rng.uniform(d.args[0], d.args[1]))
    elif d.kind == "choice":
        v = d.args[int(rng.integers(0, len(d.args)))]
    else:
        v = d.args[0]
    return v if d.p is None or u < d.p else d.otherwise


def situations(study: Study) -> list[tuple[tuple[str, Any], ...]]:
    """The drawn settings of each situation (one empty situation without ``[random]``)."""
    if not study.situations:
        return [()]
    rng = np.random.default_rng(study.situation_seed)
    return [tuple((d.key, _draw(d, rng)) for d in study.draws) for _ in range(study.situations)]


def cells(study: Study) -> list[tuple[tuple[str, Any], ...]]:
    """The cells of ``[axes]`` run: the full product, or its seeded sample (in product
    order)."""
    product = list(
        itertools.product(*[list(zip(itertools.repeat(a.key), a.values)) for a in study.axes])
    )
    if study.sample is None:
        return [tuple(c) for c in product]
    rng = np.random.default_rng(study.sample_seed)
    picked = sorted(int(i) for i in rng.choice(len(product), size=study.sample, replace=False))
    return [tuple(product[i]) for i in picked]


def _shared(study: Study) -> dict[str, Any]:
    return {
        "code": code_digest(),
        "inputs": inputs_digest(study.scenario),
        "sim": study.sim,
        "success": str(study.success) if study.success else None,
        "fixed": [[k, v] for k, v in study.fixed],
    }


def expand(study: Study) -> list[Task]:
    """Every run of the study, in its order (see the module docstring)."""
    shared = _shared(study)
    out: list[Task] = []
    sits = situations(study)
    for s, drawn in enumerate(sits):
        for cell in cells(study):
            values = (*drawn, *cell)
            out.append(
                Task(
                    index=len(out),
                    situation=s if study.situations else None,
                    values=values,
                    key=task_key(shared, values),
                )
            )
    return out


def _names(study: Study) -> dict[str, dict[str, str]]:
    """The label of each value of each axis, by the value's JSON text."""
    return {
        a.key: {label(v): lab for v, lab in zip(a.values, a.labels, strict=True)}
        for a in study.axes
    }


def figure_data(
    study: Study, cell_list: Sequence[tables.Cell], tests: Sequence[tables.PairedTest]
) -> Any:
    """What the study's figures draw (:class:`smtplan.viz.study.StudyFigureData`)."""
    from smtplan.viz.study import CellBars, Interval, PairedDiffs, StudyFigureData

    def iv(e: tables.Estimate, scale: float = 1.0) -> Interval:
        if e.value is None:
            return Interval(None)
        return Interval(e.value / scale, (e.low or 0) / scale, (e.high or 0) / scale)

    bars = tuple(
        CellBars(
            c.name,
            dict(c.labels).get("norms"),
            iv(c.success),
            iv(c.woken),
            iv(c.time_to_success_ms, 1000.0),
            iv(c.violation_ms, 1000.0),
        )
        for c in cell_list
    )
    words = {"time_to_success_ms": "time to success (s)", "violation_ms": "violated time (s)"}
    paired = tuple(
        PairedDiffs(
            (", ".join(v for _, v in t.group) + ": " if t.group else "") + f"{t.b} - {t.a}",
            words[t.outcome],
            tuple(d / 1000.0 for d in t.differences),
            t.p_holm,
        )
        for t in tests
        if t.test == "wilcoxon"
    )
    return StudyFigureData(study.name, bars, paired, study.stats.confidence)


def run_study(
    study: Study,
    out: Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    pool: str | Pool | None = None,
    progress: IO[str] | None = None,
    fresh: bool = False,
    cache: bool = True,
    timings: bool = True,
    figures: bool = True,
) -> StudyResult:
    """Run ``study`` and write its files into ``out`` (see the module docstring).

    ``cache`` keeps each run's result in ``out/cache`` (``fresh`` ignores what is there);
    ``timings`` writes ``timings.csv``; ``figures`` draws the figures.

    Raises
    ------
    SmtPlanError
        A pool that cannot run here, an output folder that cannot be written.
    """
    started = time.monotonic()
    try:
        chosen = Pool(pool) if pool is not None else (Pool.DASK if scheduler else default_pool())
    except ValueError:
        raise SmtPlanError(
            f"pool must be one of {', '.join(p.value for p in Pool)}, got {pool!r}"
        ) from None
    if scheduler is not None and chosen is not Pool.DASK:
        raise SmtPlanError("a scheduler runs Dask tasks: leave out the pool, or use pool dask")
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise SmtPlanError(f"cannot make the output folder {out}: {exc}") from None
    store = ResultCache(out / "cache" if cache else None)
    if fresh:
        store.clear()
    tasks = expand(study)
    records: dict[int, dict[str, Any]] = {}
    todo = []
    for t in tasks:
        hit = store.get(t.key)
        if hit is not None:
            records[t.index] = {**hit, "index": t.index}
        else:
            todo.append(t)
    cached = len(records)
    bar = Progress(len(todo), progress, label="runs")
    failures = [0]

    def done(record: dict[str, Any]) -> None:
        records[record["index"]] = record
        if record.get("error") is not None:
            failures[0] += 1
        if not record.get("lost"):
            store.put(record["key"], record)
        bar.advance(note=f"{failures[0]} failed" if failures[0] else "")

    job = Job(study.scenario, study.sim, study.success, study.fixed)
    n_workers = run_tasks(job, todo, done, pool=chosen, workers=workers, scheduler=scheduler)
    if todo:
        bar.finish(note=f"{failures[0]} failed" if failures[0] else "")
    names = _names(study)
    rows = [tables.row_of(t.index, t.situation, t.values, names, records[t.index]) for t in tasks]
    cell_list = tables.summarise(study, rows)
    tests = tables.paired_tests(study, rows)
    result = StudyResult(
        study,
        out,
        rows,
        cell_list,
        tests,
        ran=len(todo),
        cached=cached,
        workers=n_workers,
        pool=chosen.value,
    )
    result.files = write_files(result, timings=timings, figures=figures)
    result.seconds = time.monotonic() - started
    return result


def write_files(result: StudyResult, *, timings: bool = True, figures: bool = True) -> list[Path]:
    """Write the study's files into ``result.out``; return them."""
    study, out = result.study, result.out
    written = []
    header, lines = tables.runs_table(study, result.rows)
    tables.write_csv(out / "runs.csv", header, lines)
    written.append(out / "runs.csv")
    parquet = _parquet(out / "runs.parquet", header, lines)
    if parquet is not None:
        written.append(parquet)
    if timings:
        tables.write_csv(out / "timings.csv", tables.TIMINGS, tables.timings_table(result.rows))
        written.append(out / "timings.csv")
    header, lines = tables.summary_table(study, result.cells)
    tables.write_csv(out / "summary.csv", header, lines)
    written.append(out / "summary.csv")
    header, lines = tables.tests_table(study, result.tests)
    tables.write_csv(out / "tests.csv", header, lines)
    written.append(out / "tests.csv")
    if not any(a.key == "norms" for a in study.axes):
        result.notes.append("tests.csv is empty: the study has no norms axis to compare")
    else:
        from smtplan.app.study.stats import scipy_available

        if not scipy_available():
            result.notes.append(
                "tests.csv has McNemar's tests only: Wilcoxon's needs scipy "
                "(pip install 'smtplan[study]')"
            )
    (out / "table.md").write_text(
        tables.table_markdown(study, result.cells) + "\n", encoding="utf-8"
    )
    written.append(out / "table.md")
    if figures:
        from smtplan.viz.study import plot_paired, plot_study

        data = figure_data(study, result.cells, result.tests)
        written += plot_study(data, out / "study.png")
        written += plot_paired(data, out / "study_paired.png")
    return written


def _typed(column: Sequence[str]) -> list[Any]:
    """A CSV column as typed values (empty cells None): booleans, integers, numbers, or text."""
    cells = [c for c in column if c != ""]
    if cells and all(c in ("true", "false") for c in cells):
        return [None if c == "" else c == "true" for c in column]
    for kind in (int, float):
        try:
            return [None if c == "" else kind(c) for c in column]
        except ValueError:
            continue
    return [None if c == "" else c for c in column]


def _parquet(path: Path, header: Sequence[str], lines: Sequence[Sequence[str]]) -> Path | None:
    """Write the runs as Parquet (typed columns) where pyarrow is installed."""
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        return None
    columns = {h: _typed([line[i] for line in lines]) for i, h in enumerate(header)}
    pq.write_table(pa.table(columns), path)
    return path
