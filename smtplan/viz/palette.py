"""The colours of every figure, from colour schemes that stay distinct for colour-blind readers.

The categorical colours are Paul Tol's (P. Tol, *Colour Schemes*, SRON technical note
SRON/EPS/TN/09-002, 2021): the *light* scheme for filled bars that carry black labels (the
roles of a timeline's rows), the *vibrant* and *high-contrast* ones for lines and marks (paths,
failures, violations, cost bars).  Within each group the colours differ in lightness as well
as in hue, so they stay apart under protanopia, deuteranopia and tritanopia (the tests check
this with a simulation of each); redundant cues (hatching, outlines, line styles, markers)
carry every distinction the colours make.  Tints are lighter shades of the role colours for
backgrounds, edges darker ones for ticks and arrows.
"""

from __future__ import annotations

from smtplan.core.refs import Role

__all__ = [
    "BODY_COLOURS",
    "COST_COLOURS",
    "EDGE_ORDERING",
    "FAILED",
    "MODE_COLOURS",
    "MODE_OTHER",
    "NOW",
    "ROLE_COLOURS",
    "ROLE_EDGES",
    "ROLE_TINTS",
    "VIOLATION",
    "VIOLATION_EDGE",
]

#: the fill of a row's bars by the role of its variable (Tol's light scheme: light cyan, light
#: yellow, mint, pale grey)
ROLE_COLOURS: dict[Role, str] = {
    Role.SENSOR: "#99ddff",
    Role.CONTEXT: "#eedd88",
    Role.ACTUATOR: "#44bb99",
    Role.UNDECLARED: "#dddddd",
}
#: darker shades of the role colours, for the ticks and arrows of planned windows
ROLE_EDGES: dict[Role, str] = {
    Role.SENSOR: "#3388aa",
    Role.CONTEXT: "#998822",
    Role.ACTUATOR: "#227755",
    Role.UNDECLARED: "#777777",
}
#: light tints of the role colours, opaque so that overlapping planned windows do not darken
ROLE_TINTS: dict[Role, str] = {
    Role.SENSOR: "#e0f4ff",
    Role.CONTEXT: "#f9f3d9",
    Role.ACTUATOR: "#d4eee5",
    Role.UNDECLARED: "#eeeeee",
}
#: the outline of a failed behaviour (Tol's vibrant red)
FAILED = "#cc3311"
#: a norm violation's fill and outline (Tol's bright red, its darker shade)
VIOLATION = "#ee6677"
VIOLATION_EDGE = "#882233"
#: the now line
NOW = "#222222"
#: the paths and marks of the world's bodies: the robot, then the people by their part (Tol's
#: high-contrast blue, vibrant orange and teal)
BODY_COLOURS: dict[str, str] = {"robot": "#004488", "tom": "#ee7733", "john": "#009988"}
#: ordering constraints in the network figure (Tol's vibrant red)
EDGE_ORDERING = "#cc3311"
#: the two costs a run can pay in the weight sweep: a norm's violation, a behaviour's cost
COST_COLOURS: dict[str, str] = {"violation": "#cc3311", "behaviour": "#0077bb"}

#: a study's cells by norm mode (Tol's vibrant blue, orange and red), and a cell of no one mode
MODE_COLOURS: dict[str, str] = {"hard": "#0077bb", "soft": "#ee7733", "off": "#cc3311"}
MODE_OTHER = "#bbbbbb"
