"""What the ``plan`` and ``run`` commands do, as library functions.

The command line only parses its arguments, calls these and prints what they return; a
program can call them the same way.

* :func:`plan_scenario` plans a scenario at one moment (:class:`PlanRequest`: the moment, the
  norm mode, the solver's time limit) and, when asked to drop or harden norms, answers the
  contrastive question too; the :class:`PlanAnswer` prints as text or JSON.
* :func:`run_request` runs a scenario in the closed loop (:class:`RunRequest`: sensors, the
  simulated world, a live view, ...).  A run that cannot go on although its input was fine
  (an expansion bound, an infeasible network) raises :class:`RunFailed`, exit status 1; bad
  input keeps its own error, exit status 2.  :func:`run_line` is the line that sums a run up,
  :func:`run_status` the exit status of a run that ended (130: interrupted).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from smtplan.core.errors import (
    DDLSemanticError,
    DDLSyntaxError,
    ScenarioError,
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

__all__ = [
    "PlanAnswer",
    "PlanRequest",
    "RunFailed",
    "RunRequest",
    "live_view",
    "plan_scenario",
    "problem_for",
    "run_line",
    "run_request",
    "run_status",
]

#: errors in what the user gave (exit status 2): a run stopped by them is not a failed run
BAD_INPUT: tuple[type[SmtPlanError], ...] = (
    DDLSyntaxError,
    DDLSemanticError,
    ScenarioError,
    TraceError,
    WorldError,
)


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
    """The plan of one moment and, when norms were dropped or hardened, the contrast."""

    plan: Plan
    contrast: Contrast | None = None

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
    SmtPlanError
        A norm to drop or harden that the domain does not have; an expansion bound reached.
    """
    problem = problem_for(scenario, request)
    result = plan(problem)
    if not (request.drop or request.harden):
        return PlanAnswer(result)
    return PlanAnswer(
        result, contrast(problem, drop=request.drop, harden=request.harden, base=result)
    )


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
        ``scripted`` (the scenario's readings) or ``keyboard``.
    sim:
        In the simulated hospital.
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
    """

    out: str | Path | None = None
    sensors: str = "scripted"
    sim: bool = False
    norms: NormMode | None = None
    seed: int | None = None
    realtime: bool = False
    end: int | None = None
    view: bool = False


def live_view() -> Any:
    """The live view's class, once a display is known to exist.

    Raises
    ------
    SmtPlanError
        There is no display to open a window on.
    """
    from smtplan.viz.live import LiveView, display_available

    if not display_available():
        raise SmtPlanError(
            "--view needs a display (DISPLAY is not set); the run's "
            "timeline.png and trajectory.csv show it afterwards"
        )
    return LiveView


def run_request(scenario: Scenario, request: RunRequest = RunRequest()) -> RunResult:
    """Run ``scenario`` in the closed loop as ``request`` says.

    Raises
    ------
    SmtPlanError
        Bad input (a domain, scenario, trace or world error) as raised; no display for the
        live view.
    RunFailed
        Any other error that stopped the run (its message and position kept).
    """
    from smtplan.app.run import run_scenario

    view = live_view() if request.view else None
    try:
        return run_scenario(
            scenario,
            request.out,
            view=view,
            sensors=request.sensors,
            sim=request.sim,
            norms=request.norms,
            seed=request.seed,
            realtime=request.realtime,
            end=request.end,
        )
    except BAD_INPUT:
        raise
    except SmtPlanError as exc:
        raise RunFailed(exc.message, exc.pos) from exc


def run_line(scenario: Scenario, result: RunResult) -> str:
    """One line that sums a run up: what was dispatched and how it went, where the outputs are."""
    s = result.summary
    return (
        f"{scenario.name}: dispatched {', '.join(s['dispatched']) or 'nothing'}; "
        f"{len(s['succeeded'])} succeeded, {len(s['failed'])} failed, "
        f"{s['violations']} violation(s), {s['replans']} replan(s), "
        f"simulated {s['sim_time_ms'] / 1000:.1f} s"
        + (f"; outputs in {result.out}" if result.out is not None else "")
    )


def run_status(result: RunResult) -> int:
    """The exit status of a run that ended: 130 when it was interrupted (Ctrl-C), else 0."""
    return 130 if result.summary.get("interrupted") else 0
