"""Figure 1's network: its data is the planner's network, its caption says exactly what is
drawn, every edge is labelled and shows its arrowhead, bounds are rounded."""

from __future__ import annotations

import re
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import pytest
from matplotlib.patches import FancyArrowPatch

from smtplan.planning.snapshot import problem_at
from smtplan.planning.solve import plan
from smtplan.scenario.loader import load_scenario
from smtplan.viz.network import (
    NetworkData,
    network_caption,
    network_from_plan,
    plot_network,
)

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def network() -> NetworkData:
    scenario = load_scenario(ROOT / "experiments" / "trials" / "trial1.toml")
    return network_from_plan(plan(problem_at(scenario, 2000)), "Figure 1")


def _edges(data: NetworkData) -> set[tuple[str, str, str]]:
    name = {n.id: n.label.split("::")[1] for n in data.nodes}
    return {(name[e.frm], name[e.to], e.label) for e in data.edges}


def test_the_network_is_the_planners(network: NetworkData) -> None:
    assert {n.label for n in network.nodes} == {
        "ChildLocation::Bedroom",
        "OtherChild::None",
        "ChildState::SkippingSchool",
        "SocialContext::NoContext",
        "RobotInteraction::FollowMe",
        "RobotMoveTo::Bedroom",
    }
    assert _edges(network) == {
        ("FollowMe", "Bedroom", "After"),
        ("SkippingSchool", "Bedroom", "Finishes"),
        ("NoContext", "None", "Finishes"),
        ("SkippingSchool", "FollowMe", "requires each other"),
        ("FollowMe", "NoContext", "requires"),
    }
    follow = next(n for n in network.nodes if n.label.endswith("FollowMe"))
    assert (follow.dmin, follow.dmax) == (2000, 20000)


def test_the_caption_says_what_is_drawn(network: NetworkData) -> None:
    caption = " ".join(network_caption(network).split())
    for rel in (
        "After(RobotInteraction::FollowMe, RobotMoveTo::Bedroom)",
        "Finishes(ChildState::SkippingSchool, ChildLocation::Bedroom)",
        "Finishes(SocialContext::NoContext, OtherChild::None)",
        "ChildState::SkippingSchool and RobotInteraction::FollowMe require each other",
        "RobotInteraction::FollowMe requires SocialContext::NoContext",
    ):
        assert rel in caption, rel
    # the paper's Figure 1 has FollowMe during the child's stay in the bedroom: this network
    # does not, and the caption does not claim it
    assert "During" not in caption and "while" not in caption
    assert len(re.findall(r"\w+\(", caption)) == 3  # exactly the three Allen constraints


def test_every_edge_is_labelled_and_its_head_is_outside_the_boxes(network: NetworkData) -> None:
    ax = plot_network(network)
    fig = ax.figure
    try:
        fig.canvas.draw()
        texts = [t.get_text() for t in ax.texts]
        for e in network.edges:
            assert e.label in texts
        boxes = [
            t.get_bbox_patch().get_window_extent()
            for t in ax.texts
            if "\n" in t.get_text()  # the nodes (label and bounds)
        ]
        assert len(boxes) == len(network.nodes)
        arrows = [p for p in ax.patches if isinstance(p, FancyArrowPatch)]
        assert len(arrows) == len(network.edges)
        for arrow in arrows:
            points = ax.transData.transform(arrow.get_path().vertices)
            for x, y in points:
                for box in boxes:
                    inside = box.x0 + 1 < x < box.x1 - 1 and box.y0 + 1 < y < box.y1 - 1
                    assert not inside, "an arrow is drawn under a node box"
    finally:
        plt.close(fig)


def test_bounds_are_rounded(network: NetworkData) -> None:
    ax = plot_network(network)
    try:
        nodes = [t.get_text() for t in ax.texts if "\n" in t.get_text()]
        assert any("start [3.5, 598] s" in t for t in nodes)
        for t in nodes:
            assert not re.search(r"\d\.\d\d", t), t
        assert min(t.get_fontsize() for t in ax.texts) >= 9
    finally:
        plt.close(ax.figure)
