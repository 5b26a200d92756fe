"""Run every experiment, write the results and regenerate every figure (``smtplan experiments``).

The experiments:

* **the paper's trials** (section 4.1): trial 1 (nobody sleeps) and trial 2 (John sleeps) on
  both encodings, ``hospital.ddl`` (the norm inside the operators, as the paper) and
  ``hospital-norms.ddl`` (first-class norms), under the selected norm modes;
* **beyond the paper**: the broken screen (hard and soft norms), the norm system off, and a
  sweep of the sleeping norm's weight under soft norms;
* **a randomised study**: the study ``experiments/studies/randomised.toml`` (N seeded
  situations with stochastic children: where Tom plays and when he reacts, whether John
  sleeps and when he wakes, whether the screen works; each under hard, soft and off norms),
  run as ``smtplan study`` runs it (:mod:`smtplan.app.study`).

Every named run is written as one JSON file under ``<results>/runs/``; ``runs.csv``
aggregates them, ``results.md`` puts the paper's trials next to what the paper reports; the
study writes its own files into ``<results>/study/`` (``runs.csv``, ``summary.csv``,
``tests.csv``, ``table.md``).  Runs go in parallel across the cores; each is deterministic for
its seed, so the results do not depend on the number of workers.

**Only ``timings.json`` changes from one run of the experiments to the next.**  What varies
between runs of the same code (planning latencies, wall-clock times) is taken out of every
other file and kept there, so that a fresh run leaves the committed results as they are.
"""

from __future__ import annotations

import csv
import json
import os
import statistics
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from pathlib import Path
from typing import Any

from smtplan.app.experiments.trials import TrialSpec, run_trial
from smtplan.app.paper import INTERACTION, procedure
from smtplan.app.progress import Progress
from smtplan.app.study import Study, StudyResult, read_study, run_study

__all__ = [
    "STUDY",
    "TIMING_KEYS",
    "ExperimentConfig",
    "catalogue",
    "run_experiments",
    "study",
    "study_records",
    "summary_line",
]

#: the randomised study, relative to the checkout
STUDY = Path("experiments") / "studies" / "randomised.toml"
#: the keys of a run's record that vary between runs of the same code (to timings.json)
TIMING_KEYS = ("plan_ms_median", "plan_ms_p95", "wall_seconds")

#: the weights of the sleeping norm in the sweep (the quick configuration's: QUICK_SWEEP)
SWEEP_WEIGHTS = (0, 1, 2, 3, 4, 5, 6, 8, 10)
QUICK_SWEEP = (1, 5, 10)


class ExperimentConfig:
    """What to run: norm modes of the trials, the study's size, and output places."""

    def __init__(
        self,
        root: Path,
        *,
        norms: str = "both",
        study_n: int = 100,
        results: Path | None = None,
        figures: Path | None = None,
        workers: int | None = None,
        sweep: Sequence[int] = SWEEP_WEIGHTS,
        gif_step_ms: int = 2000,
    ) -> None:
        self.root = root
        self.modes = ["hard", "soft"] if norms == "both" else [norms]
        self.study_n = study_n
        self.results = results or root / "experiments" / "results"
        self.figures = figures or root / "figures"
        self.workers = workers or min(2, os.cpu_count() or 1)
        self.sweep = tuple(sweep)
        self.gif_step_ms = gif_step_ms

    @classmethod
    def preset(
        cls,
        root: Path,
        *,
        quick: bool = False,
        norms: str = "both",
        study: int | None = None,
        out: Path | None = None,
        workers: int | None = None,
    ) -> ExperimentConfig:
        """The configuration ``smtplan experiments`` runs.

        Parameters
        ----------
        root:
            The checkout (its trials; its results and figures unless ``out`` is given).
        quick:
            A reduced configuration: 3 study trials, sweep weights :data:`QUICK_SWEEP`,
            animations at 6 s a frame.
        norms:
            The norm modes of the paper's trials: ``hard``, ``soft`` or ``both``.
        study:
            Situations in the randomised study (default 100, ``quick``: 3), each run under
            the three norm modes.
        out:
            Write ``results/`` and ``figures/`` here instead of the checkout's.
        workers:
            Parallel runs (default: 2 or the core count).
        """
        return cls(
            root,
            norms=norms,
            study_n=study if study is not None else (3 if quick else 100),
            results=(out / "results") if out else None,
            figures=(out / "figures") if out else None,
            workers=workers,
            sweep=QUICK_SWEEP if quick else SWEEP_WEIGHTS,
            gif_step_ms=6000 if quick else 2000,
        )


def catalogue(cfg: ExperimentConfig) -> list[TrialSpec]:
    """The named trials: the paper's and the ones beyond it."""
    specs: list[TrialSpec] = []
    for n in (1, 2):
        for dom in ("hospital", "hospital-norms"):
            for mode in cfg.modes:
                specs.append(
                    TrialSpec(
                        name=f"trial{n}-{dom}-{mode}",
                        scenario=f"experiments/trials/trial{n}.toml",
                        domain=f"domains/{dom}.ddl",
                        norms=mode,
                        group="paper",
                        label=f"Trial {n} ({dom}.ddl, {mode} norms)",
                        keep_trajectory=(dom == "hospital" and mode == cfg.modes[0]),
                        frame_ms=cfg.gif_step_ms
                        if dom == "hospital" and mode == cfg.modes[0]
                        else 0,
                    )
                )
    for mode in ("hard", "soft"):
        specs.append(
            TrialSpec(
                name=f"screen-broken-{mode}",
                scenario="experiments/trials/screen_broken.toml",
                norms=mode,
                group="beyond",
                label=f"Screen broken, {mode} norms",
            )
        )
    specs.append(
        TrialSpec(
            name="norms-off",
            scenario="experiments/trials/norms_off.toml",
            norms="off",
            group="beyond",
            label="Norms off: John sleeps",
        )
    )
    for w in cfg.sweep:
        specs.append(
            TrialSpec(
                name=f"sweep-w{w}",
                scenario="experiments/trials/trial2.toml",
                domain="domains/hospital-norms.ddl",
                norms="soft",
                weights={"QuietNearSleepers": w},
                group="sweep",
                label=f"Trial 2, soft norms, weight {w}",
            )
        )
    return specs


def study(cfg: ExperimentConfig) -> Study:
    """The randomised study with the configuration's number of situations."""
    spec = read_study(cfg.root / STUDY)
    return replace(spec, situations=cfg.study_n)


def study_records(result: StudyResult) -> list[dict[str, Any]]:
    """The study's runs as the records :func:`study_summary` reads (one per run that ended)."""
    out = []
    for row in result.rows:
        if not row.ok:
            continue
        o = row.record["outcome"]
        out.append(
            {
                "norms": row.value("norms"),
                "success": o["success"],
                "time_to_school_ms": o["time_to_success_ms"],
                "john_woken": o["woken"] > 0,
                "violations": o["violations"],
                "violation_ms": o["violation_ms"],
                "replans": o["replans"],
            }
        )
    return out


def _run(args: tuple[TrialSpec, str]) -> dict[str, Any]:
    spec, root = args
    return run_trial(spec, Path(root))


def _run_all(
    specs: Sequence[TrialSpec], cfg: ExperimentConfig, on_done: Callable[[int], None]
) -> list[dict[str, Any]]:
    """Run the named trials (in parallel on ``cfg.workers`` processes), in their order."""
    jobs = [(s, str(cfg.root)) for s in specs]
    if cfg.workers <= 1:
        out = []
        for i, job in enumerate(jobs):
            out.append(_run(job))
            on_done(i + 1)
        return out
    results: list[dict[str, Any]] = []
    with ProcessPoolExecutor(max_workers=cfg.workers) as pool:
        for i, record in enumerate(pool.map(_run, jobs, chunksize=1)):
            results.append(record)
            on_done(i + 1)
    return results


# -- tables --------------------------------------------------------------------------------------

_CSV = [
    "name",
    "group",
    "scenario",
    "domain",
    "norms",
    "seed",
    "interaction",
    "success",
    "time_to_school_ms",
    "john_woken",
    "violations",
    "violation_ms",
    "violation_weight",
    "replans",
    "solves",
    "sim_time_ms",
    "dispatched",
]


def _row(r: dict[str, Any]) -> dict[str, Any]:
    t = r["trial"]
    return {
        "name": t["name"],
        "group": t["group"],
        "scenario": r["scenario"],
        "domain": r["domain"],
        "norms": r["norms"],
        "seed": t["seed"],
        "interaction": r["interaction"] or "",
        "success": r["success"],
        "time_to_school_ms": r["time_to_school_ms"],
        "john_woken": r["john_woken"],
        "violations": r["violations"],
        "violation_ms": r["violation_ms"],
        "violation_weight": r["violation_weight"],
        "replans": r["replans"],
        "solves": r["solves"],
        "sim_time_ms": r["sim_time_ms"],
        "dispatched": " ".join(r["dispatched"]),
    }


def write_csv(records: Iterable[dict[str, Any]], path: Path) -> None:
    with path.open("w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=_CSV)
        w.writeheader()
        for r in records:
            w.writerow(_row(r))


def _short(ref: str | None) -> str:
    return "-" if ref is None else ref.split("::", 1)[1]


def paper_table(records: Sequence[dict[str, Any]]) -> str:
    """The paper's trials, each outcome next to what the paper reports."""
    lines = [
        "| trial | domain | norms | interaction (smtplan) | paper | rest of the procedure | "
        "Tom in school | John woken | violations |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in records:
        t = r["trial"]
        trial = int(t["name"].split("-")[0].removeprefix("trial"))
        expected = INTERACTION[trial]
        same = r["dispatched"] == list(procedure(expected))
        ok = "yes" if r["interaction"] == expected else "**no**"
        lines.append(
            f"| {trial} | {t['domain'].split('/')[-1]} | {r['norms']} | "
            f"{_short(r['interaction'])} ({ok}) | {_short(expected)} | "
            f"{'same' if same else 'differs: ' + ', '.join(map(_short, r['dispatched']))} | "
            f"{'yes' if r['success'] else 'no'} | {'yes' if r['john_woken'] else 'no'} | "
            f"{r['violations']} |"
        )
    return "\n".join(lines)


def beyond_table(records: Sequence[dict[str, Any]]) -> str:
    lines = [
        "| trial | norms | behaviours dispatched | Tom in school at | John woken | "
        "violations (weight) | replans |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in records:
        school = "-" if r["time_to_school_ms"] is None else f"{r['time_to_school_ms'] / 1000:.0f} s"
        lines.append(
            f"| {r['trial']['label']} | {r['norms']} | "
            f"{', '.join(map(_short, r['dispatched']))} | {school} | "
            f"{'yes' if r['john_woken'] else 'no'} | {r['violations']} "
            f"({r['violation_weight']}) | {r['replans']} |"
        )
    return "\n".join(lines)


def study_summary(records: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    out = []
    for mode in ("hard", "soft", "off"):
        rs = [r for r in records if r["norms"] == mode]
        if not rs:
            continue
        times = [r["time_to_school_ms"] / 1000 for r in rs if r["time_to_school_ms"]]
        out.append(
            {
                "norms": mode,
                "trials": len(rs),
                "success_pct": round(100 * sum(r["success"] for r in rs) / len(rs), 1),
                "time_to_school_s_median": round(statistics.median(times), 1) if times else None,
                "violations_per_trial": round(sum(r["violations"] for r in rs) / len(rs), 2),
                "violation_s_per_trial": round(
                    sum(r["violation_ms"] for r in rs) / len(rs) / 1000, 2
                ),
                "john_woken_pct": round(100 * sum(r["john_woken"] for r in rs) / len(rs), 1),
                "replans_per_trial": round(sum(r["replans"] for r in rs) / len(rs), 2),
            }
        )
    return out


def study_table(summary: Sequence[dict[str, Any]]) -> str:
    lines = [
        "| norms | trials | Tom in school | time to school (median) | violations / trial | "
        "violated s / trial | John woken | replans / trial |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for s in summary:
        lines.append(
            f"| {s['norms']} | {s['trials']} | {s['success_pct']} % | "
            f"{s['time_to_school_s_median']} s | {s['violations_per_trial']} | "
            f"{s['violation_s_per_trial']} | {s['john_woken_pct']} % | "
            f"{s['replans_per_trial']} |"
        )
    return "\n".join(lines)


# -- the whole job ---------------------------------------------------------------------------------


def run_experiments(cfg: ExperimentConfig, *, progress: Any = sys.stderr) -> dict[str, Any]:
    """Run everything, write results and figures; return an index of what was written."""
    from smtplan.app.experiments import figures as F

    started = time.monotonic()
    named = catalogue(cfg)
    bar = Progress(len(named), progress, label="trials")
    records = _run_all(named, cfg, lambda _: bar.advance())
    bar.finish()
    studied: StudyResult | None = None
    if cfg.study_n:
        studied = run_study(
            study(cfg),
            cfg.results / "study",
            pool="processes" if cfg.workers > 1 else "serial",
            workers=cfg.workers,
            progress=progress,
            cache=False,
            timings=False,
            figures=False,
        )
    runs_dir = cfg.results / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    cfg.figures.mkdir(parents=True, exist_ok=True)
    for old in runs_dir.glob("*.json"):
        old.unlink()
    timings: dict[str, Any] = {"runs": {}}
    for r in records:
        timings["runs"][r["trial"]["name"]] = {k: r.pop(k) for k in TIMING_KEYS if k in r}
        (runs_dir / f"{r['trial']['name']}.json").write_text(json.dumps(r) + "\n")
    write_csv(records, cfg.results / "runs.csv")
    by_name = {r["trial"]["name"]: r for r in records}
    paper = [r for r in records if r["trial"]["group"] == "paper"]
    beyond = [r for r in records if r["trial"]["group"] == "beyond"]
    sweep = [r for r in records if r["trial"]["group"] == "sweep"]
    summary = study_summary(study_records(studied)) if studied is not None else []
    if studied is not None:
        timings["study"] = _study_timings(studied)
    md = [
        "# Results",
        "",
        "Generated by `smtplan experiments`; every run is in `runs/`, the randomised study's "
        "in `study/`.",
        "",
        "## The paper's trials (section 4.1)",
        "",
        paper_table(paper),
        "",
        "## Beyond the paper",
        "",
        beyond_table(beyond),
        "",
        "## Weight sweep (trial 2, soft norms)",
        "",
        beyond_table(sweep),
        "",
    ]
    if summary:
        md += ["## Randomised study", "", study_table(summary), ""]
    (cfg.results / "results.md").write_text("\n".join(md))
    if cfg.results == cfg.root / "experiments" / "results":
        _update_readme(cfg.root / "README.md", "\n".join(md[4:]).replace("## ", "### "))
    # figures (each as PNG, PDF and SVG with its caption beside it, see figures.py)
    first = cfg.modes[0]
    t1, t2 = by_name[f"trial1-hospital-{first}"], by_name[f"trial2-hospital-{first}"]
    lead1 = "The paper's Figure 3: the time-lines of trial 1 (nobody sleeps),"
    lead2 = "The paper's Figure 4: the time-lines of trial 2 (John sleeps),"
    written = [
        F.figure1(cfg.root, "experiments/trials/trial1.toml", cfg.figures / "fig1_network.png"),
        F.world_figure(t1, cfg.figures / "fig2_world.png", F.world_caption(t1)),
        F.timeline_figure(
            t1, cfg.figures / "fig3_trial1_timeline.png", F.timeline_caption(t1, lead1)
        ),
        F.timeline_figure(
            t2, cfg.figures / "fig4_trial2_timeline.png", F.timeline_caption(t2, lead2)
        ),
    ]
    for r in beyond:
        written.append(
            F.timeline_figure(
                r,
                cfg.figures / f"timeline_{r['trial']['name']}.png",
                F.timeline_caption(r, f"{r['trial']['label']}:"),
            )
        )
    if sweep:
        written.append(
            F.plot_weight_sweep(
                sweep, cfg.figures / "weight_sweep.png", F.weight_sweep_caption(sweep)
            )
        )
    if studied is not None:
        written += _study_figures(studied, cfg.figures)
    for n, t in ((1, t1), (2, t2)):
        written.append(
            F.animate_trial(
                t,
                cfg.figures / f"trial{n}.gif",
                step_ms=cfg.gif_step_ms,
                caption=F.animation_caption(t, f"Trial {n}", cfg.gif_step_ms),
            )
        )
    if cfg.figures == cfg.root / "figures":
        F.update_readme_figures(cfg.root / "README.md", written)
    results = ["runs.csv", "results.md", "runs/"]
    if studied is not None:
        results += [f"study/{p.name}" for p in studied.files]
    index = {
        "runs": len(records) + (len(studied.rows) if studied is not None else 0),
        "figures": [str(p.relative_to(cfg.figures)) for p in written],
        "results": results,
    }
    (cfg.results / "index.json").write_text(json.dumps(index, indent=2) + "\n")
    timings["seconds"] = round(time.monotonic() - started, 1)
    (cfg.results / "timings.json").write_text(json.dumps(timings, indent=2) + "\n")
    index["seconds"] = timings["seconds"]
    return index


def _study_timings(result: StudyResult) -> dict[str, Any]:
    """The study's planning latencies by norm mode (median and p95 of the runs' medians)."""
    out: dict[str, Any] = {}
    for mode in ("hard", "soft", "off"):
        lat = [
            r.record["timing"]["solve_ms_median"]
            for r in result.rows
            if r.ok and r.value("norms") == mode
        ]
        if lat:
            out[mode] = {
                "runs": len(lat),
                "plan_ms_median": round(statistics.median(lat), 2),
                "plan_ms_p95": round(sorted(lat)[int(0.95 * (len(lat) - 1))], 2),
            }
    return out


def _study_figures(result: StudyResult, folder: Path) -> list[Path]:
    """The study's figures into the figures folder (each as PNG, PDF and SVG with its caption);
    returns the PNGs."""
    from smtplan.app.study.runner import figure_data
    from smtplan.viz.study import plot_paired, plot_study

    data = figure_data(result.study, result.cells, result.tests)
    data = replace(data, title="")
    runs = len(result.rows)
    where = "`experiments/studies/randomised.toml`"
    study = plot_study(
        data,
        folder / "study.png",
        caption=f"The randomised study ({runs} runs, {where}): each cell's share of successes "
        "and of runs where someone was woken (Wilson intervals), its median time to success and "
        "violated time (bootstrap intervals).",
    )
    paired = plot_paired(
        data,
        folder / "study_paired.png",
        caption=f"The randomised study ({runs} runs, {where}): the paired differences between "
        "norm modes on the same situations, with Holm-adjusted p-values.",
    )
    return [study[0], paired[0]]


def summary_line(index: dict[str, Any], cfg: ExperimentConfig) -> str:
    """What a finished run of the experiments says: runs, time, where its outputs are."""
    return (
        f"{index['runs']} runs in {index['seconds']} s; results in {cfg.results}, "
        f"{len(index['figures'])} figures in {cfg.figures}"
    )


def _update_readme(readme: Path, tables: str) -> None:
    """Replace the README's results block (between its markers) with the new tables."""
    if not readme.is_file():
        return
    text = readme.read_text(encoding="utf-8")
    start, end = "<!-- results:start -->", "<!-- results:end -->"
    if start not in text or end not in text:
        return
    head, rest = text.split(start, 1)
    _, tail = rest.split(end, 1)
    readme.write_text(f"{head}{start}\n{tables.strip()}\n{end}{tail}", encoding="utf-8")
