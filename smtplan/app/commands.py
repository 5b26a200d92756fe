"""What the ``plan`` and ``run`` commands do, as library functions.

The public API (:mod:`smtplan.api`) calls these, and the command line calls the API; each
prints what they return.

* :func:`plan_scenario` plans a scenario at one moment (:class:`PlanRequest`: the moment, the
  norm mode, the solver's time limit) and, when asked to drop or harden norms, answers the
  contrastive question too; the :class:`PlanAnswer` prints as text or JSON and carries the
  notes that say what was planned: the moment when it was the default, the goals that are
  moot, a norm mode that changes nothing.
* :func:`run_request` runs a scenario in the closed loop (:class:`RunRequest`: sensors, the
  executor, the simulated world, a live view, ...).  A run that cannot go on although its
  input was fine (an expansion bound, an infeasible network) raises :class:`RunFailed`, exit
  status 1; bad input keeps its own error, exit status 2.  :func:`run_line` is the line that
  sums a run up, :func:`run_status` the exit status of a run that ended (130: interrupted).
* :func:`view_problem` says in one line why a live view cannot open here, if it cannot.
"""

from __future__ import annotations

import os
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from smtplan.app.notes import check_moment, moot_note, norms_note
from smtplan.core.errors import (
    DDLSemanticError,
    DDLSyntaxError,
    Diagnostic,
    ScenarioError,
    Severity,
    SmtPlanError,
    TraceError,
    WorldError,
)
from smtplan.core.norms import NormMode
from smtplan.planning.contrast import Contrast, contrast
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Problem
from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.model import Scenario

if TYPE_CHECKING:  # the run's wiring is imported by the run alone: planning needs none of it
    from smtplan.app.run import RunResult
    from smtplan.execution.interfaces import Executor, SensorSource

__all__ = [
    "PlanAnswer",
    "PlanRequest",
    "RunFailed",
    "RunRequest",
    "check_moment",
    "live_view",
    "moot_note",
    "norms_note",
    "plan_scenario",
    "problem_for",
    "run_line",
    "run_request",
    "run_status",
    "view_problem",
]

#: errors in what the user gave (exit status 2): a run stopped by them is not a failed run
BAD_INPUT: tuple[type[SmtPlanError], ...] = (
    DDLSyntaxError,
    DDLSemanticError,
    ScenarioError,
    TraceError,
    WorldError,
)

#: matplotlib backends that draw into files, never into a window
_FILE_BACKENDS = frozenset({"agg", "cairo", "pdf", "pgf", "ps", "svg", "template"})


# -- plan --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class PlanRequest:
    """What to plan: the moment, the norm mode, the time limit, the contrasts to draw.

    Attributes
    ----------
    at:
        The moment (ms); None: the scenario's last reading.
    norms:
        The norm mode; None: the scenario's.
    timeout_ms:
        The solver's time limit; None: the scenario's planner setting.
    drop, harden:
        Norms to plan without, and to plan with as hard, for a contrastive answer.
    """

    at: int | None = None
    norms: NormMode | None = None
    timeout_ms: int | None = None
    drop: tuple[str, ...] = ()
    harden: tuple[str, ...] = ()


@dataclass(frozen=True)
class PlanAnswer:
    """The plan of one moment, the contrast when norms were dropped or hardened, and the
    notes that say what was planned (warnings and notes, printed before the answer)."""

    plan: Plan
    contrast: Contrast | None = None
    notes: tuple[Diagnostic, ...] = ()

    def to_json(self) -> dict[str, Any]:
        """The contrast's JSON when there is one (it holds both plans), else the plan's."""
        return self.contrast.to_json() if self.contrast is not None else self.plan.to_json()

    def to_text(self) -> str:
        """The plan, then the contrast after a blank line."""
        if self.contrast is None:
            return self.plan.to_text()
        return f"{self.plan.to_text()}\n\n{self.contrast.to_text()}"


def problem_for(scenario: Scenario, request: PlanRequest = PlanRequest()) -> Problem:
    """The planning problem of ``scenario`` at the request's moment, mode and time limit."""
    problem = problem_at(scenario, request.at, norms=request.norms)
    if request.timeout_ms is not None:
        settings = replace(problem.settings, timeout_ms=request.timeout_ms)
        problem = replace(problem, settings=settings)
    return problem


def plan_scenario(scenario: Scenario, request: PlanRequest = PlanRequest()) -> PlanAnswer:
    """Plan ``scenario`` as ``request`` says, with the contrast when norms are dropped/hardened.

    Raises
    ------
    ScenarioError
        A moment outside [0, horizon].
    SmtPlanError
        A norm to drop or harden that the domain does not have; an expansion bound reached.
    """
    check_moment(scenario, request.at)
    problem = problem_for(scenario, request)
    result = plan(problem)
    notes: list[Diagnostic] = []
    norms = norms_note(scenario, request.norms)
    if norms is not None:
        notes.append(norms)
    if request.at is None:
        notes.append(
            Diagnostic(
                Severity.NOTE,
                f"planned at {result.now} ms, the time of the last reading (the default "
                "moment; --at MS plans another)",
            )
        )
    moot = moot_note(result, scenario)
    if moot is not None:
        notes.append(moot)
    found = (
        contrast(problem, drop=request.drop, harden=request.harden, base=result)
        if request.drop or request.harden
        else None
    )
    return PlanAnswer(result, found, tuple(notes))


# -- run ---------------------------------------------------------------------------------------


class RunFailed(SmtPlanError):
    """The input was fine but the run could not go on (exit status 1)."""

    exit_status = 1


@dataclass(frozen=True)
class RunRequest:
    """How to run a scenario (the options of ``smtplan run``).

    Attributes
    ----------
    out:
        Where ``events.jsonl``, ``summary.json`` and the figures go (None: nowhere).
    sensors:
        ``scripted`` (the scenario's readings), ``keyboard``, or a sensor source.
    executor:
        An executor of one's own (None: the built-in one, or the world with ``sim``).
    sim:
        In the simulated world.
    norms:
        The norm mode; None: the scenario's.
    seed:
        The simulated world's seed; None: the scenario's.
    realtime:
        Pace the ticks to the wall clock.
    end:
        Stop at this time (ms); None: the scenario's end.
    view:
        A live window of the world and the timeline (needs a display).
    domain:
        When the scenario is given as a path: a domain file to use instead of its own.
    """

    out: str | Path | None = None
    sensors: str | SensorSource = "scripted"
    sim: bool = False
    norms: NormMode | None = None
    seed: int | None = None
    realtime: bool = False
    end: int | None = None
    view: bool = False
    executor: Executor | None = None
    domain: str | Path | None = None


def view_problem(sim: bool) -> str | None:
    """Why a live view cannot open here, in one line (None: it can)."""
    if not sim:
        return "--view shows the simulated world: use it with --sim"
    if sys.platform.startswith("linux") and not (
        os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
    ):
        return "--view needs a display, and neither DISPLAY nor WAYLAND_DISPLAY is set"
    import matplotlib

    chosen = os.environ.get("MPLBACKEND")
    backend = matplotlib.get_backend().lower()
    if backend in _FILE_BACKENDS:
        if chosen:
            return f"--view needs a window, and MPLBACKEND={chosen!r} draws into files only"
        where = os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")
        return f"--view cannot open a window: no display answers at {where!r}"
    return None


def live_view() -> Any:
    """The live view's class, once a window is known to be possible.

    Raises
    ------
    SmtPlanError
        No window can open here (the line says why).
    """
    problem = view_problem(sim=True)
    if problem is not None:
        raise SmtPlanError(problem)
    from smtplan.viz.live import LiveView

    return LiveView


def run_request(
    scenario: Scenario | str | Path,
    request: RunRequest = RunRequest(),
    *,
    on_warning: Any = None,
    stop: Any = None,
    status: Any = None,
) -> RunResult:
    """Run ``scenario`` (or the scenario file at that path) in the closed loop as ``request``
    says.  ``on_warning`` is called with each warning line before the run starts, ``stop``
    after each tick (True ends the run); ``status`` is where the live status line goes.

    Raises
    ------
    SmtPlanError
        Bad input (a domain, scenario, trace or world error) as raised; no window for the
        live view.
    RunFailed
        Any other error that stopped the run (its message and position kept).
    """
    from smtplan.app.run import run_scenario

    if request.view:
        problem = view_problem(request.sim)
        if problem is not None:
            raise SmtPlanError(problem)
    view = live_view() if request.view else None

    try:
        return run_scenario(
            scenario,
            request.out,
            domain=request.domain,
            view=view,
            sensors=request.sensors,
            executor=request.executor,
            sim=request.sim,
            norms=request.norms,
            seed=request.seed,
            realtime=request.realtime,
            end=request.end,
            on_warning=on_warning,
            stop=stop,
            status_stream=status,
        )
    except BAD_INPUT:
        raise
    except SmtPlanError as exc:
        raise RunFailed(exc.message, exc.pos) from exc


def run_line(result: RunResult) -> str:
    """One line that sums a run up: what was dispatched and how it went, where the outputs are."""
    s = result.summary
    return (
        f"{s['scenario']}: dispatched {', '.join(s['dispatched']) or 'nothing'}; "
        f"{len(s['succeeded'])} succeeded, {len(s['failed'])} failed, "
        f"{s['violations']} violation(s), {s['replans']} replan(s), "
        f"simulated {s['sim_time_ms'] / 1000:.1f} s"
        + (f"; outputs in {result.out}" if result.out is not None else "")
    )


def run_status(result: RunResult) -> int:
    """The exit status of a run that ended: 130 when it was interrupted (Ctrl-C), else 0."""
    return 130 if result.summary.get("interrupted") else 0
