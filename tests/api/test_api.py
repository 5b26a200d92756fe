"""The public API: lazy exports from the package, scenarios built and changed in code and
checked as files are, plans with typed attributes, contrastive questions, runs with sensor
sources and executors of one's own, and the notebook-style tour in docs/examples."""

from __future__ import annotations

import dataclasses
import json
import pydoc
import re
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import pytest

import smtplan
from smtplan import api
from tests.study import office as office_example

ROOT = Path(__file__).resolve().parents[2]
TRIAL2 = ROOT / "experiments" / "trials" / "trial2.toml"

OFFICE = office_example.DOMAIN


@pytest.fixture(scope="module")
def office() -> smtplan.Scenario:
    domain = smtplan.parse_domain(OFFICE, "office.ddl")
    return smtplan.build_scenario(
        domain,
        horizon=60_000,
        end=20_000,
        readings={"Desk": [(0, "Occupied")], "Phone": [(0, "Ringing")]},
        norms="soft",
        name="office",
    )


def _behaviours(p: smtplan.Plan) -> list[str]:
    return [str(a.ref) for a in p.new_activities() if a.role is smtplan.Role.ACTUATOR]


# -- the package -------------------------------------------------------------------------------


def test_the_package_loads_nothing_until_a_name_of_the_api_is_used() -> None:
    script = (
        "import sys, smtplan\n"
        "print(sorted(m for m in sys.modules if m.startswith('smtplan.')))\n"
        "smtplan.plan\n"
        "print('smtplan.api' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.stdout.splitlines() == ["[]", "True"], out.stderr


def test_the_package_exports_exactly_the_api() -> None:
    assert smtplan.__all__ == sorted([*api.__all__, "__version__"])
    for name in api.__all__:
        assert getattr(smtplan, name) is getattr(api, name), name
    assert set(smtplan.__all__) <= set(dir(smtplan))
    with pytest.raises(AttributeError, match=r"^module 'smtplan' has no attribute 'nope'$"):
        smtplan.nope  # noqa: B018


def test_help_lists_the_api() -> None:
    text = pydoc.render_doc(smtplan, renderer=pydoc.plaintext)
    for name in ("build_scenario(", "plan(", "run(", "study(", "drop_norm(", "class Plan"):
        assert name in text, name


# -- scenarios ---------------------------------------------------------------------------------


def test_a_scenario_in_code_is_the_scenario_of_the_same_file(
    office: smtplan.Scenario, tmp_path: Path
) -> None:
    (tmp_path / "office.ddl").write_text(OFFICE)
    (tmp_path / "office.toml").write_text(
        'name = "office"\ndomain = "office.ddl"\nhorizon = 60000\nend = 20000\n'
        'norms = "soft"\n[[sensor]]\nname = "Desk"\nreadings = [[0, "Occupied"]]\n'
        '[[sensor]]\nname = "Phone"\nreadings = [[0, "Ringing"]]\n'
    )
    from_file = smtplan.load_scenario(tmp_path / "office.toml")
    for f in dataclasses.fields(smtplan.Scenario):
        if f.name not in ("path", "diagnostics", "sensors"):
            assert getattr(office, f.name) == getattr(from_file, f.name), f.name

    def readings(sc: smtplan.Scenario) -> list[tuple[int, str, str, int | None]]:
        # the same readings; only those of the file say where they are written
        return [(r.time, r.sensor, r.value, r.expected_end) for r in sc.readings()]

    assert readings(office) == readings(from_file)
    assert [r.source for r in from_file.readings()] == ["office.toml:8", "office.toml:11"]


@pytest.mark.parametrize(
    ("keys", "message"),
    [
        ({"horizon": 0}, "'horizon' must be at least 1, got 0"),
        ({"end": 70_000}, "end (70000) is after the horizon (60000)"),
        (
            {"readings": {"Door": [(0, "Open")]}},
            "Door is not a sensor of domain Office (sensors: Desk, Phone)",
        ),
        ({"norms": "loud"}, "'norms.mode' must be one of hard, soft, off, got 'loud'"),
        ({"weights": {"Quiet": 2}}, "no norm 'Quiet' in domain Office"),
        # a goal of a value the actuator does not declare, as in a file
        (
            {"goals": ["Robot::Dance"]},
            "Dance is not a declared value of Robot (Announce, ShowNote)",
        ),
        ({"goals": ["Robot::ShowNote"]}, None),
    ],
)
def test_a_scenario_in_code_is_checked_as_a_file(keys: dict[str, Any], message: str | None) -> None:
    domain = smtplan.parse_domain(OFFICE, "office.ddl")
    args = {"horizon": 60_000, **keys}
    if message is None:
        assert smtplan.build_scenario(domain, **args).goals[0].ref == smtplan.ActivityRef(
            "Robot", "ShowNote"
        )
        return
    with pytest.raises(smtplan.SmtPlanError) as err:
        smtplan.build_scenario(domain, **args)
    assert str(err.value).startswith(message), str(err.value)


def test_replace_changes_what_the_planner_reads(office: smtplan.Scenario) -> None:
    assert _behaviours(smtplan.plan(office, at=1000)) == ["Robot::ShowNote"]
    cheap = smtplan.replace(office, weights={"QuietDuringCalls": 1})
    assert cheap.settings.norm_weights == cheap.norm_weights == (("QuietDuringCalls", 1),)
    p = smtplan.plan(cheap, at=1000)
    assert _behaviours(p) == ["Robot::Announce"]
    assert [(v.norm, v.weight) for v in p.violations] == [("QuietDuringCalls", 1)]
    assert p.cost_violations == 1 and p.cost_behaviours == 0
    hard = smtplan.replace(cheap, norms="hard")
    assert hard.norms is smtplan.NormMode.HARD and hard.norm_weights == cheap.norm_weights
    assert _behaviours(smtplan.plan(hard, at=1000)) == ["Robot::ShowNote"]
    later = smtplan.replace(office, readings={"Desk": [(0, "Occupied")]}, end=30_000)
    assert [s.name for s in later.sensors] == ["Desk"] and later.end == 30_000
    assert _behaviours(smtplan.plan(later, at=1000)) == ["Robot::Announce"]
    assert office.end == 20_000  # the original is a value: unchanged


def test_a_change_that_would_be_ignored_is_refused(office: smtplan.Scenario) -> None:
    with pytest.raises(ValueError, match=r"use smtplan\.replace"):
        dataclasses.replace(office, norm_weights=(("QuietDuringCalls", 1),))
    with pytest.raises(TypeError) as err:
        smtplan.replace(office, colour="red")
    assert str(err.value).startswith("replace() cannot change colour; it changes horizon, tick")
    with pytest.raises(smtplan.SmtPlanError, match=r"^no norm 'Quiet' in domain Office"):
        smtplan.replace(office, weights={"Quiet": 1})


def test_replace_keeps_the_positions_of_what_it_does_not_change() -> None:
    sc = smtplan.load_scenario(TRIAL2)
    soft = smtplan.replace(sc, norms="soft", planner={"timeout_ms": 500})
    assert soft.sensors == sc.sensors
    assert [s.pos for s in soft.sensors] == [s.pos for s in sc.sensors]
    assert soft.settings.timeout_ms == 500 and soft.settings.max_depth == sc.settings.max_depth


# -- plans -------------------------------------------------------------------------------------


def test_a_plan_is_typed_and_gives_its_json(office: smtplan.Scenario) -> None:
    p = smtplan.plan(office, at=1000)
    assert p.status is smtplan.PlanStatus.PLAN and p.outcome is smtplan.Outcome.OPTIMAL
    (note,) = [a for a in p.activities if a.ref == smtplan.ActivityRef("Robot", "ShowNote")]
    assert isinstance(note, smtplan.PlanActivity)
    assert note.start == (1000, 58000) and note.end == (3000, 60000)
    assert p.unplanned == () and p.violations == ()
    assert p.to_json() == json.loads(json.dumps(p.to_json()))
    assert p.to_json()["activities"][-1]["value"] in ("ShowNote", "OnCall", "Due")


def test_a_planner_plans_moment_after_moment_as_plan_does(office: smtplan.Scenario) -> None:
    with smtplan.Planner() as planner:
        for t in (0, 1000, 1500, 4000):
            assert planner.plan(office, at=t).to_json() | {"solve_seconds": 0, "stats": {}} == (
                smtplan.plan(office, at=t).to_json() | {"solve_seconds": 0, "stats": {}}
            )
        with pytest.raises(smtplan.SmtPlanError, match="outside the scenario's time"):
            planner.plan(office, at=70_000)


def test_a_moment_outside_the_scenario_is_refused(office: smtplan.Scenario) -> None:
    with pytest.raises(smtplan.SmtPlanError) as err:
        smtplan.plan(office, at=70_000)
    assert str(err.value) == "at 70000 is outside the scenario's time, 0 to its horizon 60000 ms"
    with pytest.raises(smtplan.SmtPlanError, match=r"^norms must be one of hard, soft, off"):
        smtplan.plan(office, norms="loud")


def test_a_norm_mode_on_a_domain_without_norms_warns() -> None:
    sc = smtplan.load_scenario(TRIAL2)  # hospital.ddl: the norm is inside its operators
    with pytest.warns(smtplan.SmtPlanWarning) as caught:
        smtplan.plan(sc, at=2000, norms="off")
    assert [str(w.message) for w in caught] == [
        "domain Hospital declares no SocialNorm, so the norm mode off changes nothing (a norm "
        "written into its operators applies in every mode)"
    ]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        smtplan.plan(sc, at=2000)
    with smtplan.Planner() as planner, pytest.warns(smtplan.SmtPlanWarning) as caught_too:
        planner.plan(sc, at=2000, norms="off")
    assert [str(w.message) for w in caught_too] == [str(w.message) for w in caught]
    assert caught_too[0].filename == __file__  # pointed at the caller, as plan's is


def test_contrastive_questions(office: smtplan.Scenario) -> None:
    why = smtplan.drop_norm(office, "QuietDuringCalls", at=1000)
    assert isinstance(why, smtplan.Contrast) and why.differs
    assert (why.added, why.removed) == (("Robot::Announce",), ("Robot::ShowNote",))
    assert why.verdict == (
        "so QuietDuringCalls is why the plan has Robot::ShowNote rather than Robot::Announce"
    )
    cheap = smtplan.replace(office, weights={"QuietDuringCalls": 1})
    strict = smtplan.harden(cheap, "QuietDuringCalls", at=1000)
    assert (strict.added, strict.removed) == (("Robot::ShowNote",), ("Robot::Announce",))
    with pytest.raises(smtplan.SmtPlanError, match=r"^no norm 'Loud' in domain Office"):
        smtplan.drop_norm(office, "Loud", at=1000)


# -- runs --------------------------------------------------------------------------------------


class _Robot:
    """An executor of one's own: each behaviour succeeds after ``factor`` x its minimum."""

    def __init__(self, factor: int = 2) -> None:
        self.factor = factor
        self.running: dict[int, smtplan.DispatchMessage] = {}
        self.seen: list[tuple[int, str]] = []

    def target(self, behaviour: smtplan.ActivityRef) -> tuple[float, float] | None:
        return None

    def dispatch(self, message: smtplan.DispatchMessage) -> None:
        self.running[message.activity_id] = message
        self.seen.append((message.time, str(message.behaviour)))

    def cancel(self, activity_id: int, now: int) -> None:
        self.running.pop(activity_id, None)

    def poll(self, now: int) -> list[smtplan.Feedback]:
        out = []
        for aid, m in list(self.running.items()):
            if now >= m.time + self.factor * m.min_duration_ms:
                out.append(smtplan.Feedback(aid, smtplan.FeedbackStatus.SUCCEEDED, now))
                del self.running[aid]
        return out


class _Desk:
    """A sensor source of one's own: the desk is occupied from 3 s on."""

    def __init__(self) -> None:
        self.given = False

    def poll(self, now: int) -> list[smtplan.Reading]:
        if now >= 3000 and not self.given:
            self.given = True
            return [smtplan.Reading(3000, "Desk", "Occupied")]
        return []


def test_a_run_with_an_executor_of_ones_own(office: smtplan.Scenario) -> None:
    robot = _Robot()
    result = smtplan.run(office, executor=robot)
    assert robot.seen == [(1000, "Robot::ShowNote")]
    assert result.summary["dispatched"] == ["Robot::ShowNote"]
    assert result.summary["state"] == "finished"
    feedback = [e for e in result.events if e["type"] == "feedback"]
    assert feedback[0]["t"] == 1000 + 2 * 2000  # twice the minimum duration, as it said
    assert result.violations == []


def test_a_run_with_a_sensor_source_of_ones_own(office: smtplan.Scenario) -> None:
    quiet = smtplan.replace(office, readings={})
    result = smtplan.run(quiet, sensors=_Desk())
    reads = [(e["t"], e["sensor"], e["value"]) for e in result.events if e["type"] == "reading"]
    assert reads == [(3000, "Desk", "Occupied")]
    assert result.summary["dispatched"] == ["Robot::Announce"]  # nobody on the phone


@pytest.mark.parametrize(
    ("kwargs", "error", "message"),
    [
        (
            {"sensors": 42},
            TypeError,
            "sensors must be 'scripted', 'keyboard' or a SensorSource (an object with "
            "poll(now) -> list[Reading]), got int",
        ),
        (
            {"executor": object()},
            TypeError,
            "executor must implement the Executor protocol (target, dispatch, cancel, poll), "
            "got object",
        ),
        (
            {"executor": _Robot(), "sim": True},
            ValueError,
            "with sim=True the simulated world carries out the behaviours: give an executor "
            "of your own without sim",
        ),
    ],
)
def test_objects_that_do_not_implement_the_protocols_are_refused(
    office: smtplan.Scenario, kwargs: dict[str, Any], error: type[Exception], message: str
) -> None:
    with pytest.raises(error) as err:
        smtplan.run(office, **kwargs)
    assert str(err.value) == message


def test_the_tour_runs_with_the_documented_api_only() -> None:
    tour = ROOT / "docs" / "examples" / "api_tour.py"
    text = tour.read_text()
    # only the package's own names: no submodule of it is imported
    imports = [line for line in text.splitlines() if line.startswith(("import ", "from "))]
    assert imports == ["import smtplan"]
    used = set(re.findall(r"\bsmtplan\.(\w+)", text))
    assert used <= set(smtplan.__all__), used - set(smtplan.__all__)
    out = subprocess.run(
        [sys.executable, str(tour)], capture_output=True, text=True, cwd=ROOT, timeout=120
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.splitlines()
    assert lines[0] == "norms: ['QuietDuringCalls']"
    assert "  Robot::ShowNote  start (1000, 58000)  end (3000, 60000)  (planned)" in lines
    assert (
        "  so QuietDuringCalls is why the plan has Robot::ShowNote rather than "
        "Robot::Announce" in lines
    )
    assert "violations: [('QuietDuringCalls', 1)]" in lines
    assert "1000 ms: start Robot::ShowNote" in lines
    assert lines[-2] == "dispatched: ['Robot::ShowNote'] violations: 0"
