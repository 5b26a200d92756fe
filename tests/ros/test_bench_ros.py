"""The ROS benchmark's arithmetic: which publication a reaction starts from, the statistics
(no ROS needed)."""

from __future__ import annotations

from smtplan.app.bench.ros import latencies, stats


def test_a_reaction_starts_at_the_last_publication_before_it_was_received() -> None:
    world = [
        {
            "type": "ros",
            "what": "published",
            "sensor": "ChildLocation",
            "value": "Bedroom",
            "wall": 1.0,
        },
        {
            "type": "ros",
            "what": "published",
            "sensor": "ChildLocation",
            "value": "Corridor",
            "wall": 9.0,
        },
        {
            "type": "ros",
            "what": "published",
            "sensor": "ChildLocation",
            "value": "Corridor",
            "wall": 10.0,
        },
        {"type": "ros", "what": "goal", "wall": 10.02},
        {"type": "world", "what": "published", "sensor": "ChildLocation", "value": "Corridor"},
    ]
    samples = [
        {
            "input": "sensor",
            "what": "ChildLocation=Corridor",
            "goal": "EscortTo::School",
            "ms": 15.0,
            "wall": 10.002,
        },
        {
            "input": "result",
            "what": "RobotMoveTo::Bedroom: SUCCEEDED",
            "goal": "X::Y",
            "ms": 7.5,
            "wall": 3.0,
        },
        {"input": "sensor", "what": "OtherChild=None", "goal": "X::Y", "ms": 1.0, "wall": 4.0},
    ]
    got = latencies({"ros": {"latency": {"samples": samples}}}, world)
    assert got == {"sensor_to_goal": [17.0], "result_to_dispatch": [7.5], "transport": [2.0]}


def test_statistics() -> None:
    assert stats([]) == {"n": 0, "median_ms": None, "p95_ms": None, "max_ms": None}
    values = [float(x) for x in range(1, 21)]
    assert stats(values) == {"n": 20, "median_ms": 10.5, "p95_ms": 20.0, "max_ms": 20.0}
