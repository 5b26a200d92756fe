"""The figures' colours stay apart for colour-blind readers: each group of colours a reader must
tell apart differs by a clear colour difference (CIELAB ΔE*76 of at least 15) under a
simulation of protanopia, deuteranopia and tritanopia (Machado, Oliveira and Fernandes 2009,
severity 1), and with normal vision."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from smtplan.core.refs import Role
from smtplan.viz import palette

#: Machado et al. (2009), severity 1.0, on linear RGB
_CVD = {
    "normal vision": np.eye(3),
    "protanopia": np.array(
        [[0.152286, 1.052583, -0.204868], [0.114503, 0.786281, 0.099216],
         [-0.003882, -0.048116, 1.051998]]
    ),
    "deuteranopia": np.array(
        [[0.367322, 0.860646, -0.227968], [0.280085, 0.672501, 0.047413],
         [-0.011820, 0.042940, 0.968881]]
    ),
    "tritanopia": np.array(
        [[1.255528, -0.076749, -0.178779], [-0.078411, 0.930809, 0.147602],
         [0.004733, 0.691367, 0.303900]]
    ),
}  # fmt: skip
_SRGB_TO_XYZ = np.array(
    [[0.4124, 0.3576, 0.1805], [0.2126, 0.7152, 0.0722], [0.0193, 0.1192, 0.9505]]
)
_WHITE = np.array([0.9505, 1.0, 1.089])
MIN_DELTA_E = 15.0


def _linear(hex_colour: str) -> np.ndarray:
    c = np.array([int(hex_colour[i : i + 2], 16) / 255 for i in (1, 3, 5)])
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _lab(linear_rgb: np.ndarray) -> np.ndarray:
    t = (_SRGB_TO_XYZ @ linear_rgb) / _WHITE
    f = np.where(t > (6 / 29) ** 3, np.cbrt(t), t / (3 * (6 / 29) ** 2) + 4 / 29)
    return np.array([116 * f[1] - 16, 500 * (f[0] - f[1]), 200 * (f[1] - f[2])])


def delta_e(a: str, b: str, vision: str) -> float:
    """ΔE*76 between two colours as seen with ``vision``."""
    m = _CVD[vision]
    seen = [_lab(np.clip(m @ _linear(c), 0.0, 1.0)) for c in (a, b)]
    return float(np.linalg.norm(seen[0] - seen[1]))


GROUPS = {
    # the rows of a timeline and its Violations row
    "timeline rows": [*palette.ROLE_COLOURS.values(), palette.VIOLATION],
    # a failed behaviour: the outline against the behaviour's fill
    "failed outline": [palette.ROLE_COLOURS[Role.ACTUATOR], palette.FAILED],
    # planned windows behind the bars, against the bars
    "windows": [palette.ROLE_TINTS[Role.ACTUATOR], palette.ROLE_COLOURS[Role.ACTUATOR]],
    "bodies": list(palette.BODY_COLOURS.values()),
    "costs": list(palette.COST_COLOURS.values()),
    "norm modes": [*palette.MODE_COLOURS.values(), palette.MODE_OTHER],
    "network edges": ["#222222", palette.EDGE_ORDERING, "#999999"],
}


@pytest.mark.parametrize("group", sorted(GROUPS))
@pytest.mark.parametrize("vision", sorted(_CVD))
def test_colours_a_reader_must_tell_apart_stay_apart(group: str, vision: str) -> None:
    for a, b in combinations(GROUPS[group], 2):
        assert delta_e(a, b, vision) >= MIN_DELTA_E, (group, a, b, vision)


def test_the_simulation_finds_what_it_should() -> None:
    # the classic red/green pair of a traffic light collapses for deuteranopes, not otherwise
    assert delta_e("#c8102e", "#3a8a3a", "deuteranopia") < MIN_DELTA_E
    assert delta_e("#c8102e", "#3a8a3a", "normal vision") > 50
    assert delta_e("#123456", "#123456", "tritanopia") == 0.0
