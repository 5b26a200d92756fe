"""Golden facts about the domain and trace files, counted independently of the reader.

The corpus counts were taken with ``grep`` over the files with ``#`` comments stripped
(``(SimpleOperator``/``(PlanningOperator``, ``(RequiredState``/``(AchievedState``,
``(Constraint``, ``(Resource `` and ``(RequiredResource`` occurrences), then checked by reading
the small files by hand.  ``requirements`` counts RequiredState and AchievedState together;
``effects`` is the AchievedStates of PlanningOperators.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT.parent / "shared" / "reference" / "metacsp"
DOMAINS = ROOT / "domains"


@dataclass(frozen=True)
class DomainCounts:
    """What one domain file holds."""

    file: str
    name: str
    operators: int
    requirements: int
    effects: int
    constraints: int
    resources: int
    resource_uses: int


CORPUS_DOMAINS: tuple[DomainCounts, ...] = (
    DomainCounts("testCausalPlanningDomain.ddl", "TestCausalPlanning", 6, 6, 1, 8, 3, 4),
    DomainCounts("testContextInference.ddl", "TestContextInference", 2, 4, 0, 4, 0, 0),
    DomainCounts("testFieldOfViewDomain.ddl", "TestSensingDom", 43, 63, 0, 116, 2, 46),
    DomainCounts("testPlanningEffects.ddl", "TestDom", 3, 5, 2, 8, 1, 1),
    DomainCounts("testProactivePlanning.ddl", "TestProactivePlanning", 8, 9, 0, 11, 3, 4),
    DomainCounts("testProactivePlanningLucia.ddl", "TestProactivePlanning", 4, 6, 0, 7, 0, 0),
    DomainCounts(
        "testSensingBeforePickAndPlaceDomain.ddl", "TestSensingDom", 43, 63, 0, 123, 2, 33
    ),
    DomainCounts(
        "testSimpleHybridPlanningDomain.ddl", "TestSimpleHybridPlanningDomain", 24, 24, 0, 57, 1, 18
    ),
    DomainCounts("testSimplePlanner.ddl", "TestDom", 6, 4, 0, 6, 3, 4),
    DomainCounts("withoutMovingCounrter.ddl", "TestSensingDomain", 37, 57, 0, 109, 2, 31),
)

HOSPITAL_DOMAINS: tuple[DomainCounts, ...] = (
    DomainCounts("hospital.ddl", "Hospital", 12, 18, 0, 16, 0, 0),
    DomainCounts("hospital-norms.ddl", "HospitalNorms", 12, 16, 0, 16, 0, 0),
)


@dataclass(frozen=True)
class TraceFacts:
    """What one trace file holds: (time, value) pairs, or none for a Controllable file."""

    file: str
    sensor: str
    controllable: bool
    readings: tuple[tuple[int, str], ...]


CORPUS_TRACES: tuple[TraceFacts, ...] = (
    TraceFacts("PIR.st", "PIR", False, ((1000, "Off()"), (7000, "On()"), (7100, "Off()"))),
    TraceFacts("RobotProprioception.st", "RobotProprioception", True, ()),
    TraceFacts("atLocation.st", "atLocation", True, ()),
    TraceFacts(
        "location.st",
        "Location",
        False,
        ((1000, "LivingRoom()"), (3000, "Kitchen()"), (20000, "DiningRoom()")),
    ),
    TraceFacts(
        "sensorA.st", "SensorA", False, ((3000, "value1"), (10000, "value1"), (15000, "value2"))
    ),
    TraceFacts(
        "sensorB.st", "SensorB", False, ((7000, "valueA"), (11000, "valueB"), (19000, "valueA"))
    ),
    TraceFacts("stove.st", "Stove", False, ((1000, "Off()"), (7000, "On()"), (15000, "Off()"))),
)
