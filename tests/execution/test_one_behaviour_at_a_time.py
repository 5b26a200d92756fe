"""An actuator does one behaviour at a time in the closed loop, the same value included.

Two goals that want the same behaviour, the second posted while the first one's behaviour
runs and not to be met by it (it must start later): the second is done after it.
Dispatching it at once would pre-empt the running one in a world that moves the robot, and
a replan at every tick would do it again and again.
"""

from __future__ import annotations

from pathlib import Path

from tests.execution.helpers import events, run_text

DOMAIN = """(Domain Waves)
(Actuator Arm (Values Wave))
(Operator (Head Arm::Wave) (Constraint Duration[3000,3000](Head)))
"""

SCENARIO = """domain = "waves.ddl"
horizon = 60000
end = 12000
[[goal]]
activity = "Arm::Wave"
[[goal]]
activity = "Arm::Wave"
constraints = ["Release[1000,60000]"]
at = 1000
"""


def test_a_second_wave_waits_for_the_first_to_finish(tmp_path: Path) -> None:
    # regression: the second wave was dispatched at 1 s, overlapping the first (3 s long)
    (tmp_path / "waves.ddl").write_text(DOMAIN, encoding="utf-8")
    result = run_text(tmp_path, SCENARIO)
    dispatched = events(result, "dispatch")
    finished = {e["id"]: e["reported_at"] for e in events(result, "feedback")}
    assert [e["activity"] for e in dispatched] == ["Arm::Wave", "Arm::Wave"]
    first, second = dispatched
    assert (first["t"], finished[first["id"]]) == (0, 3000)
    assert second["t"] >= finished[first["id"]]
    assert result.summary["failed"] == [] and result.summary["goals"] == {
        "goal0": "achieved",
        "goal1": "achieved",
    }
