"""An office domain and scenario for the studies' tests (not the hospital): a robot delivers a
message to whoever sits at a desk, by announcing it (a sound) or by showing a note (which costs
3); a norm asks for quiet while the phone rings, with a weight.

Under hard norms the robot shows the note; under soft norms it announces when the norm weighs
less than the note costs (weight 1) and shows the note when it weighs more (weight 10); with
norms off it announces, and the violation is measured.
"""

from __future__ import annotations

from pathlib import Path

DOMAIN = """(Domain Office)
(Sensor Desk (Values Occupied Free))
(Sensor Phone (Values Ringing Silent))
(ContextVariable Visit (Values Due))
(ContextVariable Call (Values OnCall))
(Actuator Robot (Values Announce ShowNote))
(Property Robot::Announce (Modality Sound))
(Property Robot::ShowNote (Modality Screen))
(Cost Robot::ShowNote 3)
(SocialNorm QuietDuringCalls (Context Call::OnCall) (Forbidden (Modality Sound)) (Weight 10))
(Operator (Head Visit::Due) (RequiredState req1 Desk::Occupied)
  (RequiredState req2 Robot::Announce) (Constraint Finishes(Head, req1)))
(Operator (Head Visit::Due) (RequiredState req1 Desk::Occupied)
  (RequiredState req2 Robot::ShowNote) (Constraint Finishes(Head, req1)))
(Operator (Head Call::OnCall) (RequiredState req1 Phone::Ringing)
  (Constraint Finishes(Head, req1)))
(SimpleOperator (Head Robot::Announce) (Constraint Duration[2000, 10000](Head)))
(SimpleOperator (Head Robot::ShowNote) (Constraint Duration[2000, 10000](Head)))
"""

SCENARIO = """name = "office"
domain = "office.ddl"
horizon = 60000
end = 30000

[[sensor]]
name = "Desk"
readings = [[0, "Occupied"]]

[[sensor]]
name = "Phone"
readings = [[0, "Ringing"]]
"""

#: norm modes x weights x 5 seeds
STUDY = """scenario = "office.toml"
name = "office"

[axes]
norms = ["hard", "soft", "off"]
"weights.QuietDuringCalls" = [1, 10]
seed = [1, 2, 3, 4, 5]
"""

#: the behaviour chosen in each cell (norms, weight)
CHOICE = {
    ("hard", "1"): "Robot::ShowNote",
    ("hard", "10"): "Robot::ShowNote",
    ("soft", "1"): "Robot::Announce",
    ("soft", "10"): "Robot::ShowNote",
    ("off", "1"): "Robot::Announce",
    ("off", "10"): "Robot::Announce",
}


def write(folder: Path, study: str = STUDY) -> Path:
    """Write the domain, the scenario and a study into ``folder``; return the study's path."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "office.ddl").write_text(DOMAIN)
    (folder / "office.toml").write_text(SCENARIO)
    (folder / "study.toml").write_text(study)
    return folder / "study.toml"
