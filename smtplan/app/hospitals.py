"""Generate hospitals of any size: the paper's domain with R rooms, K children and B robots.

The paper's hospital (``domains/hospital-norms.ddl``) has one child, one roommate and one
robot.  To measure how the planner scales this module writes the same story for
``R`` bedrooms along a corridor plus a schoolroom, ``K`` children (each in a bedroom; each
bedroom has a roommate who may sleep) and ``B`` robots, as DDL text and a scripted scenario,
deterministically from a seed:

* sensors ``ChildLocation_k`` (Bedroom, Corridor, School) per child and ``Roommate_r``
  (Sleeping, None) per bedroom; contexts ``ChildState_k`` (SkippingSchool, Engaged,
  InTheSchool) and ``Social_r`` (Silent, NoContext);
* per robot ``b`` the behaviour timelines ``Interaction_b`` (``FollowMe_k``,
  ``DisplayFollowMe_k``, ``Welcome_k``), ``MoveTo_b`` (``Room_r``, ``School``) and
  ``Escort_b`` (``Child_k``);
* the paper's operator shapes: SkippingSchool has one operator per way of telling the child
  (per robot and per behaviour), Engaged and InTheSchool one per robot, FollowMe and
  DisplayFollowMe come after a move of at least 1500 ms to the child's bedroom;
* first-class norms: ``(Property ... (Modality Sound) (SoundFor Child_k))`` on the sound
  behaviours addressed to child ``k``, ``(Cost ... 3)`` on displaying, and per child ``k`` in
  bedroom ``r`` a norm ``QuietRoom_r_Child_k`` forbidding the sounds for ``k`` while
  ``Social_r::Silent`` holds and ``k`` is in the bedroom (weight 10: soft under
  ``--norms soft``).

The scenario brings the children to the school one by one, 2 s apart (the robots welcome
each), and then, once everyone is there, lets one child at a time skip school: bedroom,
corridor 20 s later (after the robot asked it to follow), school 45 s after the start, as in
trial 2 of the paper.  Which child skips in which episode, how children are spread over the
bedrooms and which roommates sleep all come from the seed.

The plain :class:`Description` (rooms, each child's bedroom, the bedrooms with a sleeping
roommate, the robots) is what the unified-planning encoding of the peers benchmark
(:mod:`smtplan.app.bench.peers`) is built from, so both planners get the same problem.

    python -m smtplan.app.hospitals --rooms 2 --children 4 --robots 2 --seed 1 --out DIR
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.core.refs import Reading

__all__ = [
    "Child",
    "Description",
    "Episode",
    "Generated",
    "HospitalSpec",
    "generate",
    "snapshot",
    "spec_for",
]

#: Durations of the paper's domain (ms), and the cost of displaying; the peers benchmark gives
#: the same to its unified-planning encoding.
MOVE_MS = (1500, 120_000)
TELL_MS = (2000, 20_000)
WELCOME_MS = (1000, 20_000)
ESCORT_MS = (3000, 180_000)
DISPLAY_COST = 3
NORM_WEIGHT = 10

#: The time between two children's arrivals in the school at the start (ms).
ARRIVAL_MS = 2000

#: When, after an episode starts, the skipping child is in the corridor and in the school.
CORRIDOR_AFTER_MS = 20_000
SCHOOL_AFTER_MS = 45_000


@dataclass(frozen=True)
class HospitalSpec:
    """The size of a generated hospital and its seed.

    Attributes
    ----------
    rooms:
        Bedrooms along the corridor (R >= 1); the schoolroom comes on top.
    children:
        Children who may skip school (K >= 1), spread over the bedrooms.
    robots:
        Robots (B >= 1), each with its own behaviour timelines.
    seed:
        Seeds every random choice (bedrooms, sleeping roommates, who skips when).
    sleeping:
        The probability that a bedroom's roommate sleeps.
    """

    rooms: int
    children: int
    robots: int
    seed: int
    sleeping: float = 0.5

    def __post_init__(self) -> None:
        for name in ("rooms", "children", "robots"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name} must be at least 1, not {getattr(self, name)}")
        if not 0.0 <= self.sleeping <= 1.0:
            raise ValueError(f"sleeping must be a probability, not {self.sleeping}")

    @property
    def name(self) -> str:
        """A file-name friendly name, e.g. ``hospital-r2-k4-b2-s1``."""
        return f"hospital-r{self.rooms}-k{self.children}-b{self.robots}-s{self.seed}"


@dataclass(frozen=True)
class Child:
    """One child: its number (1-based) and its bedroom (1-based)."""

    index: int
    bedroom: int

    @property
    def name(self) -> str:
        return f"Child_{self.index}"


@dataclass(frozen=True)
class Episode:
    """Child ``child`` skips school at ``start`` (ms): bedroom, corridor, school."""

    start: int
    child: int

    @property
    def corridor(self) -> int:
        return self.start + CORRIDOR_AFTER_MS

    @property
    def school(self) -> int:
        return self.start + SCHOOL_AFTER_MS


@dataclass(frozen=True)
class Description:
    """The hospital in plain terms (what the peer encoding reads).

    Attributes
    ----------
    rooms:
        The number of bedrooms (numbered 1..rooms).
    robots:
        The number of robots (numbered 1..robots).
    children:
        Every child with its bedroom.
    sleeping:
        The bedrooms whose roommate sleeps, in increasing order.
    """

    rooms: int
    robots: int
    children: tuple[Child, ...]
    sleeping: tuple[int, ...]

    def bedroom(self, child: int) -> int:
        """The bedroom of child ``child`` (1-based)."""
        return self.children[child - 1].bedroom

    def children_in(self, room: int) -> tuple[int, ...]:
        """The children whose bedroom is ``room``."""
        return tuple(c.index for c in self.children if c.bedroom == room)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-ready data (``from_dict`` reads it back)."""
        return {
            "rooms": self.rooms,
            "robots": self.robots,
            "children": [{"index": c.index, "bedroom": c.bedroom} for c in self.children],
            "sleeping": list(self.sleeping),
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> Description:
        """Read what ``to_dict`` wrote."""
        return cls(
            rooms=int(data["rooms"]),
            robots=int(data["robots"]),
            children=tuple(Child(int(c["index"]), int(c["bedroom"])) for c in data["children"]),
            sleeping=tuple(int(r) for r in data["sleeping"]),
        )


@dataclass(frozen=True)
class Generated:
    """A generated hospital: its DDL, its scenario (as TOML and as readings), its description.

    ``scenario_toml`` names its domain ``domain_file`` (relative to the scenario), so
    :meth:`write` puts both files in one directory.
    """

    spec: HospitalSpec
    ddl: str
    scenario_toml: str
    readings: tuple[Reading, ...]
    description: Description
    episodes: tuple[Episode, ...]
    horizon: int
    end: int
    domain_file: str = ""
    scenario_file: str = ""

    def write(self, directory: str | Path) -> tuple[Path, Path]:
        """Write the domain and the scenario into ``directory``; return both paths."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        ddl = out / self.domain_file
        scenario = out / (self.scenario_file or f"{self.spec.name}.toml")
        ddl.write_text(self.ddl)
        scenario.write_text(self.scenario_toml)
        return ddl, scenario


def spec_for(children: int, robots: int, seed: int = 1, sleeping: float = 0.5) -> HospitalSpec:
    """The scaling runs' spec: ``ceil(K / 2)`` bedrooms for ``K`` children."""
    return HospitalSpec(math.ceil(children / 2), children, robots, seed, sleeping)


# -- the description --------------------------------------------------------------------------


def describe(spec: HospitalSpec) -> Description:
    """Spread the children over the bedrooms and decide which roommates sleep (seeded).

    The children are dealt round-robin to the bedrooms in a seeded order, so every bedroom
    gets ``floor(K/R)`` or ``ceil(K/R)`` of them.
    """
    rng = random.Random(f"hospital:{spec.seed}:layout")
    order = list(range(1, spec.children + 1))
    rng.shuffle(order)
    bedroom = {k: (i % spec.rooms) + 1 for i, k in enumerate(order)}
    sleeping = tuple(r for r in range(1, spec.rooms + 1) if rng.random() < spec.sleeping)
    children = tuple(Child(k, bedroom[k]) for k in range(1, spec.children + 1))
    return Description(spec.rooms, spec.robots, children, sleeping)


# -- the domain -------------------------------------------------------------------------------


def _values(values: list[str]) -> str:
    return " ".join(values)


def domain_text(spec: HospitalSpec, desc: Description) -> str:
    """The DDL of the generated hospital (see the module docstring)."""
    K, R, B = spec.children, spec.rooms, spec.robots
    kids = range(1, K + 1)
    rooms = range(1, R + 1)
    bots = range(1, B + 1)
    out: list[str] = [
        f"# A generated hospital ({spec.name}): {R} bedroom(s) and a schoolroom, {K} "
        f"child(ren), {B} robot(s).",
        "# Written by smtplan.app.hospitals from domains/hospital-norms.ddl's story; do not edit.",
        "",
        f"(Domain Hospital_R{R}_K{K}_B{B})",
        "",
    ]
    for k in kids:
        out.append(f"(Sensor ChildLocation_{k} (Values Bedroom Corridor School))")
    for r in rooms:
        out.append(f"(Sensor Roommate_{r} (Values Sleeping None))")
    for k in kids:
        out.append(f"(ContextVariable ChildState_{k} (Values SkippingSchool Engaged InTheSchool))")
    for r in rooms:
        out.append(f"(ContextVariable Social_{r} (Values Silent NoContext))")
    interaction = [f"{v}_{k}" for k in kids for v in ("FollowMe", "DisplayFollowMe", "Welcome")]
    places = [f"Room_{r}" for r in rooms] + ["School"]
    escorts = [f"Child_{k}" for k in kids]
    for b in bots:
        out.append(f"(Actuator Interaction_{b} (Values {_values(interaction)}))")
        out.append(f"(Actuator MoveTo_{b} (Values {_values(places)}))")
        out.append(f"(Actuator Escort_{b} (Values {_values(escorts)}))")
    out.append("")
    out.append("# --- properties, costs and norms ---")
    for b in bots:
        for k in kids:
            out.append(
                f"(Property Interaction_{b}::FollowMe_{k} (Modality Sound) (SoundFor Child_{k}))"
            )
            out.append(
                f"(Property Interaction_{b}::Welcome_{k} (Modality Sound) (SoundFor Child_{k}))"
            )
            out.append(f"(Property Interaction_{b}::DisplayFollowMe_{k} (Modality Screen))")
            out.append(f"(Cost Interaction_{b}::DisplayFollowMe_{k} {DISPLAY_COST})")
    for child in desc.children:
        k, r = child.index, child.bedroom
        out += [
            f"(SocialNorm QuietRoom_{r}_Child_{k}",
            f"  (Context Social_{r}::Silent)",
            f"  (Scope ChildLocation_{k}::Bedroom)",
            f"  (Forbidden (SoundFor Child_{k}))",
            f"  (Weight {NORM_WEIGHT}))",
        ]
    out.append("")
    out.append("# --- context inference ---")
    for child in desc.children:
        k = child.index
        for b in bots:
            for how in ("FollowMe", "DisplayFollowMe"):
                out += [
                    "(Operator",
                    f"  (Head ChildState_{k}::SkippingSchool)",
                    f"  (RequiredState req1 ChildLocation_{k}::Bedroom)",
                    f"  (RequiredState req2 Interaction_{b}::{how}_{k})",
                    "  (Constraint Finishes(Head, req1)))",
                ]
        for b in bots:
            out += [
                "(Operator",
                f"  (Head ChildState_{k}::Engaged)",
                f"  (RequiredState req1 ChildLocation_{k}::Corridor)",
                f"  (RequiredState req2 Escort_{b}::Child_{k})",
                "  (Constraint Finishes(Head, req1)))",
            ]
        for b in bots:
            out += [
                "(Operator",
                f"  (Head ChildState_{k}::InTheSchool)",
                f"  (RequiredState req1 ChildLocation_{k}::School)",
                f"  (RequiredState req2 Interaction_{b}::Welcome_{k})",
                "  (Constraint Finishes(Head, req1)))",
            ]
    for r in rooms:
        for ctx, reading in (("Silent", "Sleeping"), ("NoContext", "None")):
            out += [
                "(Operator",
                f"  (Head Social_{r}::{ctx})",
                f"  (RequiredState req1 Roommate_{r}::{reading})",
                "  (Constraint Finishes(Head, req1)))",
            ]
    out.append("")
    out.append("# --- behaviours ---")
    tell_lo, tell_hi = TELL_MS
    for child in desc.children:
        k, r = child.index, child.bedroom
        for b in bots:
            for how in ("FollowMe", "DisplayFollowMe"):
                out += [
                    "(Operator",
                    f"  (Head Interaction_{b}::{how}_{k})",
                    f"  (RequiredState req1 MoveTo_{b}::Room_{r})",
                    f"  (RequiredState req2 ChildState_{k}::SkippingSchool)",
                    "  (Constraint After(Head, req1))",
                    f"  (Constraint Duration[{MOVE_MS[0]}, INF](req1))",
                    f"  (Constraint Duration[{tell_lo}, {tell_hi}](Head)))",
                ]
            out += [
                "(Operator",
                f"  (Head Interaction_{b}::Welcome_{k})",
                f"  (RequiredState req1 ChildState_{k}::InTheSchool)",
                f"  (Constraint Duration[{WELCOME_MS[0]}, {WELCOME_MS[1]}](Head)))",
                "(Operator",
                f"  (Head Escort_{b}::Child_{k})",
                f"  (RequiredState req1 ChildState_{k}::Engaged)",
                f"  (Constraint Duration[{ESCORT_MS[0]}, {ESCORT_MS[1]}](Head)))",
            ]
    for b in bots:
        for place in places:
            out += [
                "(Operator",
                f"  (Head MoveTo_{b}::{place})",
                f"  (Constraint Duration[{MOVE_MS[0]}, {MOVE_MS[1]}](Head)))",
            ]
    return "\n".join(out) + "\n"


# -- the scenario -----------------------------------------------------------------------------


def arrival_time(child: int) -> int:
    """When child ``child`` (1-based) arrives in the school at the start of the scenario.

    One child every ``ARRIVAL_MS``, so that each arrival is a planning step of one welcome
    (all of them at once would be one step with ``K`` welcome goals, a different benchmark).
    """
    return ARRIVAL_MS * (child - 1)


def settle_time(spec: HospitalSpec) -> int:
    """When the first child skips: once every child has arrived and been welcomed."""
    return arrival_time(spec.children) + 20_000


def episodes_for(spec: HospitalSpec, count: int, period_ms: int) -> tuple[Episode, ...]:
    """``count`` skipping episodes: children in a seeded order, cycled when ``count > K``."""
    rng = random.Random(f"hospital:{spec.seed}:episodes")
    order = list(range(1, spec.children + 1))
    rng.shuffle(order)
    t0 = settle_time(spec)
    return tuple(Episode(t0 + i * period_ms, order[i % len(order)]) for i in range(count))


def readings_for(desc: Description, episodes: tuple[Episode, ...]) -> tuple[Reading, ...]:
    """Children arrive in the school one by one; each episode: bedroom, corridor, school."""
    src = "hospital_gen"
    out = [
        Reading(arrival_time(c.index), f"ChildLocation_{c.index}", "School", None, src)
        for c in desc.children
    ]
    for r in range(1, desc.rooms + 1):
        out.append(
            Reading(0, f"Roommate_{r}", "Sleeping" if r in desc.sleeping else "None", None, src)
        )
    for ep in episodes:
        sensor = f"ChildLocation_{ep.child}"
        out += [
            Reading(ep.start, sensor, "Bedroom", None, src),
            Reading(ep.corridor, sensor, "Corridor", None, src),
            Reading(ep.school, sensor, "School", None, src),
        ]
    return tuple(sorted(out, key=lambda r: (r.time, r.sensor)))


def scenario_text(
    spec: HospitalSpec,
    domain_file: str,
    readings: tuple[Reading, ...],
    horizon: int,
    end: int,
    norms: str,
    timeout_ms: int | None,
) -> str:
    """The TOML scenario of the readings (its domain named relative to the scenario file)."""
    by_sensor: dict[str, list[Reading]] = {}
    for r in readings:
        by_sensor.setdefault(r.sensor, []).append(r)
    lines = [
        f"# Generated by smtplan.app.hospitals ({spec.name}); do not edit.",
        f'name = "{spec.name}"',
        f'description = "{spec.children} child(ren) in {spec.rooms} bedroom(s), '
        f'{spec.robots} robot(s), seed {spec.seed}"',
        f'domain = "{domain_file}"',
        f"horizon = {horizon}",
        "tick = 1000",
        f"end = {end}",
        f'norms = "{norms}"',
    ]
    if timeout_ms is not None:
        lines += ["", "[planner]", f"timeout_ms = {timeout_ms}"]
    for sensor, rs in by_sensor.items():
        cells = ", ".join(f'[{r.time}, "{r.value}"]' for r in rs)
        lines += ["", "[[sensor]]", f'name = "{sensor}"', f"readings = [{cells}]"]
    return "\n".join(lines) + "\n"


def generate(
    spec: HospitalSpec,
    *,
    episodes: int = 1,
    period_ms: int = 90_000,
    norms: str = "hard",
    timeout_ms: int | None = None,
) -> Generated:
    """Generate the hospital of ``spec``: its DDL, its scenario and its description.

    Parameters
    ----------
    spec:
        The sizes and the seed.
    episodes:
        How many times a child skips school (one child at a time, ``period_ms`` apart).
    period_ms:
        The time between the starts of two episodes.
    norms:
        The scenario's norm mode (``hard``, ``soft`` or ``off``).
    timeout_ms:
        The planner's time limit written in the scenario (None: the planner's default).

    Returns
    -------
    Generated
        Everything, deterministic in ``spec`` and the arguments.
    """
    if episodes < 0:
        raise ValueError(f"episodes must be >= 0, not {episodes}")
    if period_ms < SCHOOL_AFTER_MS + 10_000:
        raise ValueError(f"period_ms must leave time for an episode, not {period_ms}")
    desc = describe(spec)
    eps = episodes_for(spec, episodes, period_ms)
    readings = readings_for(desc, eps)
    last = eps[-1].start + period_ms if eps else settle_time(spec)
    end = last
    horizon = end + 600_000
    domain_file = f"{spec.name}.ddl"
    return Generated(
        spec=spec,
        ddl=domain_text(spec, desc),
        scenario_toml=scenario_text(spec, domain_file, readings, horizon, end, norms, timeout_ms),
        readings=readings,
        description=desc,
        episodes=eps,
        horizon=horizon,
        end=end,
        domain_file=domain_file,
    )


def snapshot(
    spec: HospitalSpec, *, norms: str = "hard", timeout_ms: int | None = None
) -> Generated:
    """One moment of the hospital, for one-shot planning (``smtplan plan --at 1000``).

    At time 0 one child (the first of the seeded episode order) is in its bedroom, skipping
    school, and every other child is in the school, not welcomed yet; the roommates sleep as
    the description says.  Planned at 1000 ms this is one problem with the skipping child's
    interaction goal and a welcome goal per child in the school: the plan-level problem the
    unified-planning encoding of the peers benchmark states too.
    """
    desc = describe(spec)
    child = episodes_for(spec, 1, 90_000)[0].child
    src = "hospital_gen"
    readings = [
        Reading(
            0, f"ChildLocation_{c.index}", "Bedroom" if c.index == child else "School", None, src
        )
        for c in desc.children
    ]
    readings += [
        Reading(0, f"Roommate_{r}", "Sleeping" if r in desc.sleeping else "None", None, src)
        for r in range(1, desc.rooms + 1)
    ]
    rs = tuple(sorted(readings, key=lambda r: (r.time, r.sensor)))
    horizon, end = 600_000, 120_000
    domain_file = f"{spec.name}.ddl"
    return Generated(
        spec=spec,
        ddl=domain_text(spec, desc),
        scenario_toml=scenario_text(spec, domain_file, rs, horizon, end, norms, timeout_ms),
        readings=rs,
        description=desc,
        episodes=(Episode(0, child),),
        horizon=horizon,
        end=end,
        domain_file=domain_file,
        scenario_file=f"{spec.name}-snapshot.toml",
    )


def main(argv: list[str] | None = None) -> int:
    """Write a generated hospital's domain and scenario (the command line)."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rooms", type=int)
    ap.add_argument("--children", type=int, required=True)
    ap.add_argument("--robots", type=int, default=1)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sleeping", type=float, default=0.5)
    ap.add_argument("--episodes", type=int, default=1)
    ap.add_argument("--norms", choices=["hard", "soft", "off"], default="hard")
    ap.add_argument("--out", type=Path, required=True, help="directory for the .ddl and .toml")
    args = ap.parse_args(argv)
    rooms = args.rooms if args.rooms is not None else math.ceil(args.children / 2)
    spec = HospitalSpec(rooms, args.children, args.robots, args.seed, args.sleeping)
    gen = generate(spec, episodes=args.episodes, norms=args.norms)
    ddl, scenario = gen.write(args.out)
    print(f"wrote {ddl} and {scenario}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
