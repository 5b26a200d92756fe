"""Random valid domains and scenarios that reach the planner.

A generated domain has sensors and context variables with declared values, actuators whose
values are behaviours (with durations, resource uses, sound or screen properties and costs),
context inference operators (``Finishes``/``During``/``Equals`` on a reading, a behaviour
posted as a requirement), behaviours that need other behaviours or contexts first, and social
norms of every kind (forbidden patterns and values, obligations with constraints, scopes,
weights) with contexts that are observed, inferred or planned.  Its scenario has readings
(some with expected ends), goals, facts, a norm mode and schedule, and a moment to plan.

Everything is drawn from one :class:`random.Random`, so a seed is a reproduction.
"""

from __future__ import annotations

import random
from dataclasses import dataclass

__all__ = ["Generated", "generate"]

_UNARY = ("Finishes", "During", "Equals", "Starts")
_BINARY = ("Before", "Meets", "During", "Overlaps", "After", "Contains", "BeforeOrMeets")


@dataclass(frozen=True)
class Generated:
    """A domain's text, a scenario's text (naming the domain as ``{domain}``) and the moment."""

    domain: str
    scenario: str
    at: int
    norms: str
    #: norms to plan without and with as hard too (the contrastive question)
    drop: tuple[str, ...] = ()
    harden: tuple[str, ...] = ()


def _duration(rng: random.Random) -> str:
    lo = rng.choice([100, 500, 1000, 2000, 5000])
    hi = rng.choice(["INF", str(lo), str(lo * 2), str(lo * 10)])
    return f"Duration[{lo},{hi}]"


def generate(rng: random.Random, *, short_timeouts: bool = False) -> Generated:
    """Draw one domain and one scenario.

    ``short_timeouts`` gives some problems a 20 ms time limit, so that the solver times out
    (in the middle of a search, a makespan step or an explanation).
    """
    lines = ["(Domain Fuzz)"]
    sensors = {
        f"S{i}": [f"s{i}v{j}" for j in range(rng.randint(2, 3))] for i in range(rng.randint(1, 2))
    }
    contexts = {
        f"C{i}": [f"c{i}v{j}" for j in range(rng.randint(1, 2))] for i in range(rng.randint(1, 2))
    }
    actuators = {
        f"A{i}": [f"a{i}v{j}" for j in range(rng.randint(1, 3))] for i in range(rng.randint(1, 3))
    }
    for name, values in sensors.items():
        lines.append(f"(Sensor {name} (Values {' '.join(values)}))")
    for name, values in contexts.items():
        lines.append(f"(ContextVariable {name} (Values {' '.join(values)}))")
    for name, values in actuators.items():
        lines.append(f"(Actuator {name} (Values {' '.join(values)}))")
    resource = rng.random() < 0.5
    if resource:
        lines.append(f"(Resource power {rng.randint(1, 2)})")
    behaviours = [f"{a}::{v}" for a, vs in actuators.items() for v in vs]
    sensor_values = [f"{s}::{v}" for s, vs in sensors.items() for v in vs]
    context_values = [f"{c}::{v}" for c, vs in contexts.items() for v in vs]

    # context inference: each context value from a reading, sometimes posting a behaviour
    for ctx in context_values:
        for _ in range(rng.randint(1, 2)):
            parts = [f"(Head {ctx})", f"(RequiredState req1 {rng.choice(sensor_values)})"]
            parts.append(f"(Constraint {rng.choice(_UNARY)}(Head, req1))")
            if rng.random() < 0.6:
                parts.append(f"(RequiredState req2 {rng.choice(behaviours)})")
                if rng.random() < 0.5:
                    parts.append(
                        f"(Constraint {rng.choice(['During', 'Contains', 'Before'])}(req2, Head))"
                    )
            lines.append(f"({rng.choice(['Operator', 'SimpleOperator'])} {' '.join(parts)})")

    # behaviours: durations, resources, an earlier behaviour or a context first
    for beh in behaviours:
        if rng.random() < 0.15:
            continue  # a primitive: dispatched as it is
        parts = [f"(Head {beh})", f"(Constraint {_duration(rng)}(Head))"]
        if resource and rng.random() < 0.6:
            parts.append("(RequiredResource power(1))")
        if rng.random() < 0.3:
            other = rng.choice([b for b in behaviours if b != beh] or context_values)
            parts.append(f"(RequiredState req1 {other})")
            parts.append(f"(Constraint {rng.choice(_BINARY)}(req1, Head))")
        if rng.random() < 0.15:
            parts.append(f"(Constraint Release[{rng.choice([0, 1000, 5000])},INF](Head))")
        lines.append(f"(SimpleOperator {' '.join(parts)})")

    # properties, costs, norms
    modalities: list[str] = []
    for beh in behaviours:
        if rng.random() < 0.5:
            modality = rng.choice(["Sound", "Screen"])
            modalities.append(f"(Modality {modality})")
            lines.append(f"(Property {beh} {modalities[-1]})")
        if rng.random() < 0.2:
            lines.append(f"(Cost {beh} {rng.randint(0, 5)})")
    names = []
    for n in range(rng.randint(0, 3)):
        name = f"N{n}"
        names.append(name)
        context = rng.choice(context_values + sensor_values + behaviours)
        parts = [f"(Context {context})"]
        if rng.random() < 0.3:
            parts.append(f"(Scope {rng.choice(sensor_values)})")
        if rng.random() < 0.5:
            forbidden = rng.choice([*modalities, rng.choice(behaviours)])
            parts.append(f"(Forbidden {forbidden})")
        else:
            parts.append(f"(Obliged {rng.choice(behaviours)})")
            relation = rng.choice(["During", "Before", "After", "Contains", "Overlaps"])
            parts.append(f"(Constraint {relation}(Obliged, Context))")
        if rng.random() < 0.6:
            parts.append(f"(Weight {rng.randint(0, 10)})")
        lines.append(f"(SocialNorm {name} {' '.join(parts)})")
    domain = "\n".join(lines) + "\n"

    # the scenario
    horizon = rng.choice([20000, 60000, 600000])
    scenario = ['domain = "{domain}"', f"horizon = {horizon}"]
    mode = rng.choice(["hard", "soft", "off"])
    scenario.append(f'norms = "{mode}"' if not names or rng.random() < 0.7 else "")
    if names and not scenario[-1]:
        scenario.pop()
        scenario.append(f'[norms]\nmode = "{mode}"')
        weights = {n: rng.randint(0, 9) for n in names if rng.random() < 0.5}
        if weights:
            scenario.append(
                "weights = {" + ", ".join(f"{k} = {v}" for k, v in weights.items()) + "}"
            )
        for _ in range(rng.randint(0, 2)):
            key = rng.choice(["enable", "disable"])
            scenario.append(
                f'[[norms.schedule]]\nat = {rng.randrange(horizon)}\n{key} = "{rng.choice(names)}"'
            )
    times: list[int] = []
    for name, values in sensors.items():
        count = rng.randint(1, 3)
        stamps = sorted(rng.sample(range(0, horizon // 2, 500), count))
        times += stamps
        readings = []
        for t in stamps:
            value = rng.choice(values)
            if rng.random() < 0.2:
                readings.append(f'[{t}, "{value}", {t + rng.choice([1000, 5000, 30000])}]')
            else:
                readings.append(f'[{t}, "{value}"]')
        scenario.append(f'[[sensor]]\nname = "{name}"\nreadings = [{", ".join(readings)}]')
    for _ in range(rng.randint(0, 2)):
        goal = rng.choice(behaviours + context_values)
        text = f'[[goal]]\nactivity = "{goal}"'
        if rng.random() < 0.4:
            text += f'\nconstraints = ["Deadline[0,{rng.choice([horizon, horizon // 2, 5000])}]"]'
        scenario.append(text)
    if rng.random() < 0.2:
        scenario.append(f'[[fact]]\nactivity = "{rng.choice(behaviours)}"\nstart = 0')
    # a short time limit now and then: a time-out must be reported as one
    limits = [500, 2000, 2000, 2000] + ([20] if short_timeouts else [])
    scenario.append(f"[planner]\ntimeout_ms = {rng.choice(limits)}")
    at = rng.choice([*times, *(t + 1000 for t in times), *(t + 5000 for t in times), 0])
    drop = tuple(n for n in names if rng.random() < 0.15)
    harden = tuple(n for n in names if n not in drop and rng.random() < 0.15)
    return Generated(domain, "\n".join(scenario) + "\n", min(at, horizon), mode, drop, harden)
