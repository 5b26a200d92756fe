"""Busy timelines, generated from a seed: many rows, readings and inferences a few hundred
milliseconds long next to long ones, runs of failed attempts, steps planned after now, and
violations close together -- what a crowded run draws."""

from __future__ import annotations

import numpy as np

from smtplan.core.refs import Role
from smtplan.execution.records import RecordStatus
from smtplan.viz.timeline import Bar, NormSpan, TimelineData

S = RecordStatus
_VALUES = (
    "Bedroom", "Corridor", "School", "InTheSchool", "SkippingSchool", "Engaged", "Silent",
    "Sleeping", "None", "Kitchen", "MeetingRoom", "Welcome", "DisplayFollowMe", "FollowMe",
    "Knock", "Wait", "A", "LongValueNameForAShortSegment",
)  # fmt: skip


def busy_timeline(seed: int, rows: int = 9) -> TimelineData:
    """A crowded timeline of ``rows`` variables over about a minute (see the module docstring)."""
    rng = np.random.default_rng(seed)
    now = int(rng.integers(20_000, 50_000))
    roles = [Role.SENSOR] * (rows // 3) + [Role.CONTEXT] * (rows // 3)
    roles += [Role.ACTUATOR] * (rows - len(roles))
    names = [f"{role.value.title()}{i}" for i, role in enumerate(roles)]
    bars: list[Bar] = []
    ident = 0

    def value() -> str:
        return str(_VALUES[int(rng.integers(len(_VALUES)))])

    def duration() -> int:
        # one in three segments short enough that no label fits in it
        if rng.random() < 0.35:
            return int(rng.integers(80, 700))
        return int(rng.integers(1500, 12_000))

    for name, role in zip(names, roles, strict=True):
        t = int(rng.integers(0, 3000))
        while t < now:
            end = min(now, t + duration())
            if role is Role.ACTUATOR:
                status, n = S.FINISHED, 1
                if rng.random() < 0.25:
                    status, n = S.FAILED, int(rng.integers(1, 4))
                v = value()
                for _ in range(n):
                    e = min(now, t + int(rng.integers(300, 1200)) if status is S.FAILED else end)
                    bars.append(
                        Bar(name, v, role, t, max(e, t + 1), status, id=ident, planned_at=t,
                            plan_start=t, plan_end=e, plan_latest_end=e + 4000)
                    )  # fmt: skip
                    ident += 1
                    t = e
                    if t >= now:
                        break
                t += int(rng.integers(0, 2000))
                continue
            status = S.OBSERVED if role is Role.SENSOR else S.INFERRED
            flex = t + int(rng.integers(50, 900)) if role is Role.CONTEXT else None
            flex = flex if flex is not None and flex < end else None
            bars.append(Bar(name, value(), role, t, max(end, t + 1), status, flex, id=ident))
            ident += 1
            t = end
        if role is Role.ACTUATOR:
            # steps planned after now, some short
            t = now + int(rng.integers(0, 1500))
            for _ in range(int(rng.integers(1, 3))):
                e = t + duration()
                bars.append(
                    Bar(name, value(), role, t, e, S.PLANNED, id=ident, planned_at=now,
                        plan_start=t, plan_end=e, plan_latest_end=None)
                )  # fmt: skip
                ident += 1
                t = e + int(rng.integers(0, 800))
    actuators = [b for b in bars if b.role is Role.ACTUATOR and b.status is not S.PLANNED]
    violations = []
    for k in range(int(rng.integers(1, 5))):
        b = actuators[int(rng.integers(len(actuators)))]
        start = b.start
        violations.append(
            NormSpan(f"Norm{k}", b.label, start, start + int(rng.integers(100, 3000)), k + 1,
                     "soft")
        )  # fmt: skip
    t_max = max([now] + [b.end for b in bars])
    return TimelineData(
        f"busy {seed}", tuple(names), tuple(roles), tuple(bars), now, t_max,
        tuple(sorted(violations, key=lambda v: v.start)), horizon=600_000,
    )  # fmt: skip
