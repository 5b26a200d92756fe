"""The public Python API of smtplan: domains, scenarios, plans, runs and studies.

Everything here is also importable from the package itself (``import smtplan``), and
everything the command line does goes through it.  ``docs/api.md`` describes each function
with an example; in short::

    import smtplan

    domain = smtplan.parse_domain(TEXT)                     # or smtplan.load_domain("x.ddl")
    sc = smtplan.build_scenario(domain, horizon=60_000,
                          readings={"Door": [(0, "Closed")]},
                          goals=["Robot::Enter"], norms="soft", weights={"Knock": 4})
    p = smtplan.plan(sc, at=1000)                           # a Plan: activities with bounds,
    p.violations, p.cost_violations, p.unplanned            # violations, costs, reasons
    sc2 = smtplan.replace(sc, norms="hard")                 # a new, checked scenario
    why = smtplan.drop_norm(sc, "Knock", at=1000)           # "why this plan?"
    r = smtplan.run(sc, executor=MyRobot())                 # the closed loop; r.events, r.summary
    smtplan.study("studies/mine.toml", out="results/")      # many runs, on Dask if installed

Scenarios are immutable values (:class:`Scenario`).  :func:`build_scenario` builds one in code with
the keys of a scenario file, read and checked by the same reader as a file, and
:func:`replace` makes a changed copy, checked the same way: a change it does not know is an
error, never silently dropped (``dataclasses.replace`` of a field the planner does not read is
refused as well).

Errors the user can act on are :class:`SmtPlanError` (one line, ``file:line:col: message``
where the input is a file); warnings about a request (a norm mode on a domain without social
norms) are issued as :class:`SmtPlanWarning` through :mod:`warnings`.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import IO, TYPE_CHECKING, Any

from smtplan.app import commands as _commands
from smtplan.app import scenarios as _scenarios
from smtplan.app.commands import PlanAnswer, PlanRequest, RunRequest
from smtplan.app.notes import check_moment, norms_note
from smtplan.core.errors import Diagnostic, ScenarioError, Severity, SmtPlanError, SourcePos
from smtplan.core.norms import NormMode
from smtplan.core.refs import ActivityRef, Reading, Role
from smtplan.ddl import load_domain as _load_domain
from smtplan.ddl import parse_domain as _parse_domain
from smtplan.ddl.model import Domain
from smtplan.ddl.summary import summary_dict, summary_text
from smtplan.execution.executors import BuiltinExecutor
from smtplan.execution.interfaces import (
    DispatchMessage,
    Executor,
    Feedback,
    FeedbackStatus,
    SensorSource,
)
from smtplan.execution.sensors import ScriptedSensors
from smtplan.planning.contrast import Contrast
from smtplan.planning.plan import Outcome, Plan, PlanActivity, PlanStatus, Unplanned
from smtplan.planning.solve import Planner as _Planner
from smtplan.planning.violations import Violation
from smtplan.scenario.loader import load_scenario as _load_scenario
from smtplan.scenario.model import Scenario

if TYPE_CHECKING:  # loaded on first use (see __getattr__): planning needs none of it
    from smtplan.app.run import RunResult
    from smtplan.app.study import Study, StudyResult
    from smtplan.execution.executive import Executive

__all__ = [
    "ActivityRef",
    "BuiltinExecutor",
    "Contrast",
    "DispatchMessage",
    "Domain",
    "Executor",
    "Feedback",
    "FeedbackStatus",
    "NormMode",
    "Outcome",
    "Plan",
    "PlanActivity",
    "PlanStatus",
    "Planner",
    "Reading",
    "Role",
    "RunResult",
    "Scenario",
    "ScriptedSensors",
    "SensorSource",
    "SmtPlanError",
    "SmtPlanWarning",
    "SourcePos",
    "Study",
    "StudyResult",
    "Unplanned",
    "Violation",
    "build_scenario",
    "check_domain",
    "drop_norm",
    "harden",
    "load_domain",
    "load_scenario",
    "load_study",
    "parse_domain",
    "plan",
    "replace",
    "run",
    "study",
]


def __getattr__(name: str) -> Any:
    """The run's and the studies' classes, loaded on first use (PEP 562), so that planning
    does not load the closed loop."""
    if name == "RunResult":
        from smtplan.app.run import RunResult

        return RunResult
    if name in ("Study", "StudyResult"):
        from smtplan.app import study as _study

        return getattr(_study, name)
    raise AttributeError(f"module 'smtplan.api' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The module's names with those loaded on first use."""
    return sorted({*globals(), *__all__})


class SmtPlanWarning(UserWarning):
    """A request that does less than it seems to (a norm mode on a domain without norms)."""


# -- domains -----------------------------------------------------------------------------------


def load_domain(path: str | Path) -> Domain:
    """Read a domain file (``.ddl``).

    Raises
    ------
    SmtPlanError
        ``file:line:col: message`` for the first thing wrong in it.
    """
    return _load_domain(path)


def parse_domain(text: str, name: str = "<string>") -> Domain:
    """Read a domain from its text; ``name`` stands for the file in positions.

    Raises
    ------
    SmtPlanError
        ``name:line:col: message`` for the first thing wrong in it.
    """
    return _parse_domain(text, name)


def check_domain(domain: Domain) -> tuple[str, dict[str, Any]]:
    """What ``smtplan check`` prints about a domain: its summary as text and as JSON data."""
    return summary_text(domain), summary_dict(domain)


# -- scenarios ---------------------------------------------------------------------------------

ReadingsArg = _scenarios.ReadingsArg


def load_scenario(path: str | Path, *, domain: str | Path | None = None) -> Scenario:
    """Read a scenario file (``.toml``); ``domain`` replaces the domain it names.

    Raises
    ------
    SmtPlanError
        ``file:line:col: message`` at the offending key (errors of the domain or a trace keep
        their own positions).
    """
    return _load_scenario(path, domain=domain)


def build_scenario(domain: Domain | str | Path, *, horizon: int, **keys: Any) -> Scenario:
    """Build a scenario in code, checked as a scenario file is.

    Parameters
    ----------
    domain:
        The domain, or the path of its file.
    horizon:
        In ms.
    keys:
        ``tick``, ``end`` (ms); ``readings``: ``{sensor: [(ms, "Value"), (ms, "Value",
        expected_end), ...]}`` or :class:`Reading` objects; ``facts``, ``goals``:
        ``"Var::Value"`` or the file's tables as dicts (``{"activity": "Var::Value",
        "constraints": ["Deadline[0,60000]"], "at": 0}``); ``norms`` (the mode),
        ``weights`` (``{norm: weight}``, replacing the domain's), ``schedule`` (switches
        ``(at_ms, norm, enabled)``); ``planner``, ``executor``, ``sim`` (those tables as
        dicts); ``seed``, ``name``, ``description``; ``base``, the folder that paths in the
        tables (traces, the world file) are relative to.

    Raises
    ------
    SmtPlanError
        For anything a scenario file could not say (the message names the key).
    TypeError
        For a keyword that is none of these.
    """
    return _scenarios.build_scenario(domain, horizon=horizon, **keys)


def replace(sc: Scenario, **changes: Any) -> Scenario:
    """A copy of ``sc`` with ``changes`` (the keywords of :func:`build_scenario` but ``domain``),
    checked as a scenario file is.

    ``weights`` replaces the scenario's weights (the norms it leaves out keep the domain's);
    ``planner``, ``executor`` and ``sim`` are merged into the scenario's tables.  What is not
    changed keeps its positions in the scenario's file.

    Raises
    ------
    TypeError
        For a keyword that is none of :func:`build_scenario`'s.
    SmtPlanError
        For a value a scenario file could not have.
    """
    return _scenarios.replace_scenario(sc, **changes)


# -- planning ----------------------------------------------------------------------------------


def _mode(norms: NormMode | str | None) -> NormMode | None:
    if norms is None or isinstance(norms, NormMode):
        return norms
    try:
        return NormMode(norms)
    except ValueError:
        modes = ", ".join(m.value for m in NormMode)
        raise ScenarioError(f"norms must be one of {modes}, got {norms!r}") from None


def answer(
    sc: Scenario,
    *,
    at: int | None = None,
    norms: NormMode | str | None = None,
    timeout_ms: int | None = None,
    drop: Sequence[str] = (),
    harden: Sequence[str] = (),
) -> PlanAnswer:
    """What ``smtplan plan`` answers: the plan, the contrast when norms are dropped or
    hardened, and the notes about the request (see :func:`plan` for the arguments)."""
    request = PlanRequest(at, _mode(norms), timeout_ms, tuple(drop), tuple(harden))
    return _commands.plan_scenario(sc, request)


def plan(
    sc: Scenario,
    *,
    at: int | None = None,
    norms: NormMode | str | None = None,
    timeout_ms: int | None = None,
) -> Plan:
    """Infer and plan ``sc`` at one moment.

    Parameters
    ----------
    at:
        The moment (ms): the readings up to it are observations, the last of each sensor
        ongoing.  Default: the time of the last reading.
    norms:
        ``hard``, ``soft`` or ``off`` (default: the scenario's).
    timeout_ms:
        The solver's time limit (default: the scenario's ``[planner] timeout_ms``).

    Returns
    -------
    Plan
        ``status``, ``activities`` (each with ``start``/``end`` bounds ``(earliest,
        latest)``), ``violations``, ``cost_violations``, ``cost_behaviours``, ``unplanned``
        (with reasons), ``explanation``, ``optimal``; ``to_json()`` and ``to_text()``.

    Raises
    ------
    SmtPlanError
        A moment outside [0, horizon], a norm mode that does not exist, an expansion bound
        reached.
    """
    check_moment(sc, at, "at")
    ans = answer(sc, at=at, norms=norms, timeout_ms=timeout_ms)
    _warn(ans.notes, stacklevel=3)
    return ans.plan


def _warn(notes: Sequence[Diagnostic | None], stacklevel: int) -> None:
    """The warnings among ``notes``, as :class:`SmtPlanWarning`s."""
    for note in notes:
        if note is not None and note.severity is Severity.WARNING:
            warnings.warn(note.message, SmtPlanWarning, stacklevel=stacklevel)


class Planner:
    """Plans moment after moment, keeping its solver from one to the next.

    For a loop of one's own (a robot, a simulator): each :meth:`plan` answers as
    :func:`plan` would at that moment, and costs what changed since the moment before,
    not the whole problem again.  The same sequence of calls gives the same plans in every
    process.  Use it as a context manager, or :meth:`close` it when done.
    """

    def __init__(self) -> None:
        self._planner = _Planner()

    def plan(
        self,
        sc: Scenario,
        *,
        at: int | None = None,
        norms: NormMode | str | None = None,
        timeout_ms: int | None = None,
    ) -> Plan:
        """Infer and plan ``sc`` at ``at`` (the arguments and errors of :func:`plan`)."""
        check_moment(sc, at, "at")
        request = PlanRequest(at, _mode(norms), timeout_ms)
        _warn([norms_note(sc, request.norms)], stacklevel=3)
        return self._planner(_commands.problem_for(sc, request))

    def close(self) -> None:
        """Free the kept solver (a later :meth:`plan` starts a fresh one)."""
        self._planner.close()

    def __enter__(self) -> Planner:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def drop_norm(
    sc: Scenario,
    *names: str,
    at: int | None = None,
    norms: NormMode | str | None = None,
    timeout_ms: int | None = None,
) -> Contrast:
    """Plan ``sc`` with and without the named norms and compare: is a norm why the plan is as
    it is?  The :class:`Contrast` has both plans, the behaviours ``added`` and ``removed``
    without the norms, ``differs`` and a one-sentence ``verdict``.

    Raises
    ------
    SmtPlanError
        A name that is not one of the domain's norms.
    """
    return _contrast(sc, at, norms, timeout_ms, drop=names)


def harden(
    sc: Scenario,
    *names: str,
    at: int | None = None,
    norms: NormMode | str | None = None,
    timeout_ms: int | None = None,
) -> Contrast:
    """Plan ``sc`` as it is and with the named norms hard, and compare (as :func:`drop_norm`).

    Raises
    ------
    SmtPlanError
        A name that is not one of the domain's norms.
    """
    return _contrast(sc, at, norms, timeout_ms, harden=names)


def _contrast(
    sc: Scenario,
    at: int | None,
    norms: NormMode | str | None,
    timeout_ms: int | None,
    **change: tuple[str, ...],
) -> Contrast:
    """The plan of ``sc`` at ``at`` against the same with the norms dropped or hardened."""
    check_moment(sc, at, "at")
    found = answer(sc, at=at, norms=norms, timeout_ms=timeout_ms, **change).contrast
    assert found is not None
    return found


# -- running -----------------------------------------------------------------------------------


def run(
    sc: Scenario | str | Path,
    *,
    sensors: str | SensorSource = "scripted",
    executor: Executor | None = None,
    sim: bool = False,
    out: str | Path | None = None,
    norms: NormMode | str | None = None,
    seed: int | None = None,
    end: int | None = None,
    realtime: bool = False,
    view: bool = False,
    domain: str | Path | None = None,
    stop: Callable[[Executive], bool] | None = None,
    status: IO[str] | None = None,
    on_warning: Callable[[str], None] | None = None,
) -> RunResult:
    """Run a scenario in the closed loop on a simulated clock.

    Parameters
    ----------
    sc:
        A scenario, or the path of a scenario file (``domain`` replaces its domain).
    sensors:
        ``"scripted"`` (the scenario's readings), ``"keyboard"``, or an object with
        ``poll(now) -> list[Reading]`` (:class:`SensorSource`).
    executor:
        An object with ``target``, ``dispatch``, ``cancel`` and ``poll`` (:class:`Executor`):
        it receives a :class:`DispatchMessage` per behaviour and answers with
        :class:`Feedback`.  Default: :class:`BuiltinExecutor` (each behaviour succeeds after
        its minimum duration), or the simulated world with ``sim``.
    sim:
        In the simulated world (its sensors and its robot).
    out:
        A folder for ``events.jsonl``, ``summary.json`` and ``timeline.png``; both JSON
        files are complete whatever ends the run.
    norms, seed, end, realtime, view:
        As ``smtplan run``'s options.
    stop:
        Called after every tick; the run ends when it returns True.
    status:
        Where the live status line goes (default: stderr, on a terminal).
    on_warning:
        Called with each warning line about the scenario before the run starts.

    Returns
    -------
    RunResult
        ``events`` (every event, as in ``events.jsonl``), ``summary`` (``summary.json``),
        ``violations``, and the ``executive`` itself.

    Raises
    ------
    SmtPlanError
        Bad input (exit status 2 at the command line) or a run that could not go on
        (``RunFailed``, status 1).
    """
    request = RunRequest(
        out=out,
        sensors=sensors,
        sim=sim,
        norms=_mode(norms),
        seed=seed,
        realtime=realtime,
        end=end,
        view=view,
        executor=executor,
        domain=domain,
    )
    return _commands.run_request(sc, request, on_warning=on_warning, stop=stop, status=status)


def run_line(result: RunResult) -> str:
    """The line ``smtplan run`` prints about a run."""
    return _commands.run_line(result)


def run_status(result: RunResult) -> int:
    """The exit status of a run that ended (130 when interrupted, else 0)."""
    return _commands.run_status(result)


# -- studies -----------------------------------------------------------------------------------


def load_study(path: str | Path) -> Study:
    """Read a study file (``STUDY.toml``: a base scenario and the axes to vary).

    Raises
    ------
    SmtPlanError
        ``file:line:col: message`` at the offending key.
    """
    from smtplan.app.study import read_study

    return read_study(path)


def study(
    spec: Study | str | Path,
    *,
    out: str | Path,
    scheduler: str | None = None,
    workers: int | None = None,
    pool: str | None = None,
    progress: IO[str] | None = None,
    fresh: bool = False,
) -> StudyResult:
    """Run every run of a study and write ``runs.csv``, ``summary.csv``, ``tests.csv``,
    ``timings.csv`` and the figures into ``out``.

    Parameters
    ----------
    spec:
        A study, or the path of a study file.
    scheduler:
        The address of a Dask scheduler (``tcp://host:8786``) to run on.
    workers:
        How many local workers (default: one per core).
    pool:
        ``dask`` (a local Dask cluster; the default when Dask is installed), ``processes``
        (local processes) or ``serial`` (this process).
    progress:
        Where the progress goes (a bar on a terminal, a line every few seconds elsewhere).
    fresh:
        Ignore the results cached in ``out`` by an earlier, interrupted, run.

    Raises
    ------
    SmtPlanError
        A study file, scenario or option that is wrong.
    """
    from smtplan.app.study import Study, read_study, run_study

    s = spec if isinstance(spec, Study) else read_study(spec)
    return run_study(
        s,
        Path(out),
        scheduler=scheduler,
        workers=workers,
        pool=pool,
        progress=progress,
        fresh=fresh,
    )


# -- the project's own jobs --------------------------------------------------------------------


def experiments(
    *,
    quick: bool = False,
    norms: str = "both",
    study_n: int | None = None,
    out: str | Path | None = None,
    workers: int | None = None,
    progress: IO[str] | None = None,
) -> str:
    """Run the project's experiments (``smtplan experiments``, from the checkout's root);
    return the line that says what was written."""
    from smtplan.app.checkout import require_checkout
    from smtplan.app.experiments.runner import ExperimentConfig, run_experiments, summary_line

    cfg = ExperimentConfig.preset(
        require_checkout("smtplan experiments"),
        quick=quick,
        norms=norms,
        study=study_n,
        out=Path(out) if out is not None else None,
        workers=workers,
    )
    return summary_line(run_experiments(cfg, progress=progress), cfg)


def bench(*, quick: bool = False, only: Sequence[str] = (), up_python: str | None = None) -> int:
    """Run the project's benchmarks (``smtplan bench``); return the exit status."""
    from smtplan.app.bench.driver import run_benchmarks

    return run_benchmarks(quick=quick, only=list(only), up_python=up_python)
