"""smtplan: socially aware, human-aware constraint-based planning on Z3.

A re-implementation of the system of "Too Cool for School - Adding Social Constraints in Human
Aware Planning": a domain language, flexible intervals with quantitative Allen relations encoded
as difference logic, context inference, causal planning and scheduling in one SMT problem, hard
and soft social norms, closed-loop execution and a simulated hospital.

The public API is importable from here (it lives in :mod:`smtplan.api`, loaded on first use, so
that ``import smtplan`` costs nothing)::

    import smtplan

    domain = smtplan.load_domain("domains/hospital-norms.ddl")
    sc = smtplan.load_scenario("experiments/trials/trial2.toml")
    plan = smtplan.plan(sc, at=2000)
    result = smtplan.run(sc)

Domains: :func:`load_domain`, :func:`parse_domain`, :func:`check_domain`.
Scenarios: :func:`load_scenario`, :func:`build_scenario` (in code), :func:`replace`.
Plans: :func:`plan`, :class:`Planner` (moment after moment), :func:`drop_norm`,
:func:`harden` (the :class:`Plan` and :class:`Contrast` answers).
Runs: :func:`run`, with sensor sources (:class:`SensorSource`) and executors
(:class:`Executor`) of one's own.
Studies: :func:`load_study`, :func:`study`.
"""

__version__ = "0.1.0"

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
    "__version__",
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

_API = frozenset(__all__) - {"__version__"}


def __getattr__(name: str) -> object:
    """Load the public API on first use of one of its names (PEP 562)."""
    if name in _API:
        from smtplan import api

        return getattr(api, name)
    raise AttributeError(f"module 'smtplan' has no attribute {name!r}")


def __dir__() -> list[str]:
    """The module's names with the API's, for ``help()`` and tab completion."""
    return sorted({*globals(), *__all__})
