"""What a command says beside its answer: the notes and warnings about what was asked.

* :func:`norms_note`: a norm mode asked for on a domain that declares no ``SocialNorm``
  changes nothing (the domain's norm, if any, is written into its operators);
* :func:`moot_note`: the goals of contexts that ended before the moment planned;
* :func:`unused_notes`: parts of a scenario that a run's sensors or executor leave out (the
  faults of ``[[executor.fault]]`` in the simulated world, the scripted readings under the
  keyboard);
* :func:`check_moment`: a moment outside the scenario's time is refused.

``plan`` and ``run`` (:mod:`smtplan.app.commands`, :mod:`smtplan.app.run`) both use them, so
each is said once, in one wording.
"""

from __future__ import annotations

from smtplan.core.errors import Diagnostic, ScenarioError, Severity
from smtplan.core.norms import NormMode
from smtplan.core.refs import Role
from smtplan.planning.plan import Plan
from smtplan.planning.problem import Origin
from smtplan.scenario.model import Scenario

__all__ = ["check_moment", "moot_note", "norms_note", "unused_notes"]


def norms_note(scenario: Scenario, norms: NormMode | None) -> Diagnostic | None:
    """A warning when a norm mode is asked for on a domain that declares no ``SocialNorm``:
    the mode then changes nothing (a norm written into the operators always applies)."""
    dom = scenario.domain
    if norms is None or dom.norms:
        return None
    return Diagnostic(
        Severity.WARNING,
        f"domain {dom.name} declares no SocialNorm, so the norm mode {norms.value} changes "
        "nothing (a norm written into its operators applies in every mode)",
        dom.pos,
    )


def unused_notes(scenario: Scenario, *, sim: bool, keyboard: bool) -> list[Diagnostic]:
    """Warnings for what a run will not use: ``[[executor.fault]]`` in the simulated world
    (the world carries out the behaviours), scripted readings under the keyboard without the
    world (the keys are the readings); each at the scenario's first entry of it."""
    out = []
    if sim and scenario.faults:
        out.append(
            Diagnostic(
                Severity.WARNING,
                "[[executor.fault]] is not used with --sim: the simulated world carries out "
                "the behaviours",
                scenario.faults[0].pos,
            )
        )
    scripted = [s for s in scenario.sensors if s.readings]
    if keyboard and not sim and scripted:
        out.append(
            Diagnostic(
                Severity.WARNING,
                "the scenario's scripted readings are not used with --sensors keyboard: the "
                "keys are the readings",
                scripted[0].pos,
            )
        )
    return out


def moot_note(answer: Plan, scenario: Scenario) -> Diagnostic | None:
    """A note naming the goals of inferred contexts that ended before the plan's moment.

    A context whose end the plan's network bounds before now asks nothing of the robot any
    more: its behaviours are not planned.  The note says which, so that a plan with none of
    them does not look like a plan that forgot them.
    """
    dom = scenario.domain
    moot = []
    for a in answer.activities:
        latest_end = a.end[1]
        if not (a.new and a.origin is Origin.INFERRED and a.operator is not None):
            continue
        if latest_end is None or latest_end >= answer.now:
            continue
        linked = {key for key, _ in a.links}
        wanted = [
            str(r.ref)
            for r in dom.operators[a.operator].requirements
            if r.key not in linked and dom.role(r.ref.variable) is Role.ACTUATOR
        ]
        if wanted:
            moot.append(f"{', '.join(wanted)} ({a.ref} ended by {latest_end} ms)")
    if not moot:
        return None
    return Diagnostic(
        Severity.NOTE,
        f"at {answer.now} ms these goals are moot, their context having ended: " + "; ".join(moot),
    )


def check_moment(scenario: Scenario, at: int | None, what: str = "--at") -> None:
    """Refuse a moment outside the scenario's time, [0, horizon].

    Raises
    ------
    ScenarioError
        One line naming ``what`` (the option or argument that gave the moment).
    """
    if at is not None and not 0 <= at <= scenario.horizon:
        raise ScenarioError(
            f"{what} {at} is outside the scenario's time, 0 to its horizon {scenario.horizon} ms"
        )
