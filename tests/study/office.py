"""An office domain and scenario for the studies' tests (not the hospital): a robot delivers a
message to whoever sits at a desk, by announcing it (a sound) or by showing a note (which costs
3); a norm asks for quiet while the phone rings, with a weight.

Under hard norms the robot shows the note; under soft norms it announces when the norm weighs
less than the note costs (weight 1) and shows the note when it weighs more (weight 10); with
norms off it announces, and the violation is measured.
"""

from __future__ import annotations

from pathlib import Path

#: the domain and the scenario of the documentation's example (docs/examples/message.*)
EXAMPLES = Path(__file__).resolve().parents[2] / "docs" / "examples"
DOMAIN = (EXAMPLES / "message.ddl").read_text(encoding="utf-8")

SCENARIO = (
    (EXAMPLES / "message.toml").read_text(encoding="utf-8").replace('"message.ddl"', '"office.ddl"')
)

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
