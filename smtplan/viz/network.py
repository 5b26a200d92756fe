"""A plan's constraint network as a graph, like the paper's Figure 1.

Nodes are activities (``Variable::Value`` with the bounds of their start and, when written,
of their duration), placed in layers by role (sensors at the bottom, inferred contexts above
them, robot behaviours on top) and, within a layer, by earliest start.  Edges join two
activities: the network's Allen constraints, solid and labelled with their relation (dotted
red when the state-variable scheduler or a norm posted them), and the requirement links of
operators that carry no temporal relation, dashed.  A requirement link that also carries an
Allen constraint is drawn once, as the constraint.  :func:`network_caption` says in words
exactly what is drawn (the figure's caption, written beside the image, not into it).
:func:`network_from_plan` extracts the data, :func:`plot_network` draws it; plotting never
solves.
"""

from __future__ import annotations

import textwrap
from dataclasses import dataclass
from enum import StrEnum
from pathlib import Path
from typing import Any, Literal

from smtplan.core.refs import Role
from smtplan.planning.plan import Plan
from smtplan.viz.palette import EDGE_ORDERING, ROLE_COLOURS
from smtplan.viz.timeline import fmt_seconds

__all__ = [
    "EdgeKind",
    "NetworkData",
    "NetworkEdge",
    "NetworkNode",
    "network_caption",
    "network_from_plan",
    "plot_network",
]

_LAYER = {Role.SENSOR: 0, Role.UNDECLARED: 1, Role.CONTEXT: 1, Role.ACTUATOR: 2}
FONT = 9.0


class EdgeKind(StrEnum):
    """What an edge of the network stands for."""

    CONSTRAINT = "constraint"  # an Allen constraint of the domain
    ORDERING = "ordering"  # posted by the scheduler or a norm
    REQUIRES = "requires"  # a requirement link without a temporal relation


@dataclass(frozen=True)
class NetworkNode:
    """An activity: its bounds in ms (``lst``/``dmax`` None: unbounded)."""

    id: int
    label: str
    role: Role
    est: int
    lst: int | None
    dmin: int | None = None
    dmax: int | None = None


@dataclass(frozen=True)
class NetworkEdge:
    """What joins ``frm`` to ``to``: Allen relations (``R(frm, to)``), a requirement link.

    ``kind`` says where it comes from (:class:`EdgeKind`); ``both`` marks requirement links
    that go both ways (drawn as one edge).
    """

    frm: int
    to: int
    relations: tuple[str, ...]
    requires: bool
    kind: EdgeKind
    both: bool = False

    @property
    def label(self) -> str:
        if self.relations:
            return ", ".join(self.relations)
        return "requires each other" if self.both else "requires"


@dataclass(frozen=True)
class NetworkData:
    """Nodes and edges of one plan's network, and its time (``now``, ``horizon``, ms)."""

    title: str
    nodes: tuple[NetworkNode, ...]
    edges: tuple[NetworkEdge, ...]
    now: int = 0
    horizon: int | None = None

    def node(self, nid: int) -> NetworkNode:
        return next(n for n in self.nodes if n.id == nid)


def network_from_plan(
    plan: Plan, title: str = "", *, variables: set[str] | None = None
) -> NetworkData:
    """The graph of a plan's activities, constraints and requirement links."""
    keep = {a.id for a in plan.activities if variables is None or a.ref.variable in variables}
    durations: dict[int, tuple[int, int | None]] = {}
    relations: dict[tuple[int, int], list[str]] = {}
    domain: dict[tuple[int, int], bool] = {}
    for c in plan.constraints:
        if c.frm not in keep:
            continue
        if c.to is None:
            if c.spec.type == "Duration" and c.spec.bounds:
                lo, hi = c.spec.bounds[0]
                old_lo, old_hi = durations.get(c.frm, (0, None))
                new_hi = hi if old_hi is None else (old_hi if hi is None else min(hi, old_hi))
                durations[c.frm] = (max(lo or 0, old_lo), new_hi)
            continue
        if c.to not in keep:
            continue
        rels = relations.setdefault((c.frm, c.to), [])
        if c.spec.type not in rels:
            rels.append(c.spec.type)
        if c.why.kind not in ("scheduler", "norm", "resource"):
            domain[(c.frm, c.to)] = True
    links: set[tuple[int, int]] = set()
    for a in plan.activities:
        if a.id not in keep:
            continue
        for _, target in a.links:
            if target in keep and target != a.id:
                links.add((a.id, target))
    nodes = tuple(
        NetworkNode(
            a.id,
            f"{a.ref.variable}::{a.ref.value}",
            a.role,
            a.start[0] or 0,
            a.start[1],
            *durations.get(a.id, (None, None)),
        )
        for a in plan.activities
        if a.id in keep
    )
    edges: list[NetworkEdge] = []
    for (frm, to), rels in relations.items():
        kind = EdgeKind.CONSTRAINT if domain.get((frm, to)) else EdgeKind.ORDERING
        edges.append(NetworkEdge(frm, to, tuple(rels), (frm, to) in links, kind))
    done: set[tuple[int, int]] = set()
    for frm, to in sorted(links):
        if (frm, to) in relations or (frm, to) in done:
            continue
        both = (to, frm) in links and (to, frm) not in relations
        if both:
            done.add((to, frm))
        edges.append(NetworkEdge(frm, to, (), True, EdgeKind.REQUIRES, both))
    return NetworkData(title, nodes, tuple(edges), plan.now, plan.horizon)


def network_caption(data: NetworkData, width: int | None = None) -> str:
    """What the drawn network holds, in words: every edge and what the bounds mean.

    One sentence a line, each wrapped to ``width`` characters when given."""
    name = {n.id: n.label for n in data.nodes}
    layer = {n.id: _LAYER.get(n.role, 1) for n in data.nodes}
    # the behaviours' edges first, then down the layers
    edges = sorted(data.edges, key=lambda e: (-layer.get(e.frm, 0), -layer.get(e.to, 0), e.frm))
    allen = [e for e in edges if e.relations]
    links = [e for e in edges if not e.relations]
    parts = []
    if allen:
        each = all(e.requires for e in allen)
        items = []
        for e in allen:
            rel = " and ".join(f"{r}({name[e.frm]}, {name[e.to]})" for r in e.relations)
            items.append(rel + (" (also a requirement link)" if e.requires and not each else ""))
        head = "Allen constraints" + (", each on a requirement link" if each else "")
        parts.append(f"{head}: {'; '.join(items)}.")
    if links:
        items = [
            f"{name[e.frm]} and {name[e.to]} require each other"
            if e.both
            else f"{name[e.frm]} requires {name[e.to]}"
            for e in links
        ]
        parts.append(f"Requirement links with no temporal relation: {'; '.join(items)}.")
    bounds = f"Bounds in seconds at t = {fmt_seconds(data.now)} s"
    if data.horizon is not None:
        bounds += f" (the horizon is {fmt_seconds(data.horizon)} s)"
    parts.append(bounds + ".")
    return "\n".join(textwrap.fill(p, width) if width else p for p in parts)


def _layout(data: NetworkData) -> dict[int, tuple[float, float]]:
    layers: dict[int, list[tuple[int, int]]] = {}
    for n in data.nodes:
        layers.setdefault(_LAYER.get(n.role, 1), []).append((n.est, n.id))
    pos: dict[int, tuple[float, float]] = {}
    for layer, items in layers.items():
        items.sort()
        k = len(items)
        for i, (_, nid) in enumerate(items):
            x = (i + 0.5) / k if k else 0.5
            # stagger crowded layers so labels do not collide
            y = layer * 1.0 + (0.22 if (k > 3 and i % 2) else 0.0)
            pos[nid] = (x * 10.0, y * 2.2)
    return pos


def _node_text(n: NetworkNode) -> str:
    lines = [n.label, f"start [{fmt_seconds(n.est)}, {fmt_seconds(n.lst)}] s"]
    if n.dmin is not None:
        lines.append(f"lasts [{fmt_seconds(n.dmin)}, {fmt_seconds(n.dmax)}] s")
    return "\n".join(lines)


_STYLES: dict[EdgeKind, tuple[Literal["-", ":", "--"], str]] = {
    EdgeKind.CONSTRAINT: ("-", "#222222"),
    EdgeKind.ORDERING: (":", EDGE_ORDERING),
    EdgeKind.REQUIRES: ("--", "#999999"),
}
_ROLE_NAMES = {
    Role.SENSOR: "sensor reading",
    Role.CONTEXT: "inferred context",
    Role.ACTUATOR: "robot behaviour",
    Role.UNDECLARED: "undeclared variable",
}
_LEGEND = {
    EdgeKind.CONSTRAINT: "Allen constraint R(A, B): A → B",
    EdgeKind.ORDERING: "scheduler / norm ordering R(A, B): A → B",
    EdgeKind.REQUIRES: "requirement link, no temporal relation",
}


def plot_network(
    data: NetworkData, ax: Any = None, path: str | Path | None = None, *, caption: str | None = None
) -> Any:
    """Draw the network on ``ax``, or on a new figure 7 in wide with its legend.

    With ``path`` the new figure is saved (PNG, PDF and SVG,
    :func:`~smtplan.viz.save.save_figure`) with ``caption`` beside it; ``data.title``, when not
    empty, is its title.
    """
    from matplotlib.patches import FancyArrowPatch

    own = ax is None
    if own:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        width, graph_in, legend_in = 7.0, 4.3, 0.75
        height = graph_in + legend_in + (0.35 if data.title else 0.1)
        fig = Figure(figsize=(width, height), dpi=150)
        FigureCanvasAgg(fig)
        bottom = legend_in / height
        ax = fig.add_axes((0.01, bottom, 0.98, graph_in / height))
    else:
        fig = ax.figure
    pos = _layout(data)
    ax.set_xlim(-0.3, 10.3)
    ys = [p[1] for p in pos.values()] or [0.0]
    ax.set_ylim(min(ys) - 0.8, max(ys) + 0.8)
    ax.axis("off")
    if data.title:
        fig.suptitle(data.title, fontsize=10, y=1 - 0.12 / fig.get_figheight())
    boxes = {}
    for n in data.nodes:
        x, y = pos[n.id]
        boxes[n.id] = ax.text(
            x,
            y,
            _node_text(n),
            ha="center",
            va="center",
            fontsize=FONT,
            zorder=3,
            bbox={
                "boxstyle": "round,pad=0.4",
                "fc": ROLE_COLOURS[n.role],
                "ec": "#333333",
            },
        )
    # place the boxes first: each arrow is then cut where it leaves and enters them, so its
    # head shows
    fig.canvas.draw()
    for e in data.edges:
        if e.frm not in pos or e.to not in pos:
            continue
        ls, colour = _STYLES[e.kind]
        arrow = FancyArrowPatch(
            pos[e.frm],
            pos[e.to],
            arrowstyle="<|-|>" if e.both else "-|>",
            mutation_scale=14,
            linestyle=ls,
            color=colour,
            linewidth=1.2,
            patchA=boxes[e.frm].get_bbox_patch(),
            patchB=boxes[e.to].get_bbox_patch(),
            shrinkA=3,
            shrinkB=3,
            zorder=4,
        )
        ax.add_patch(arrow)
        (x0, y0), (x1, y1) = pos[e.frm], pos[e.to]
        ax.text(
            (x0 + x1) / 2,
            (y0 + y1) / 2,
            e.label,
            fontsize=FONT,
            color=colour,
            ha="center",
            va="center",
            zorder=5,
            bbox={"boxstyle": "round,pad=0.2", "fc": "white", "ec": "none", "alpha": 0.9},
        )
    if own:
        from matplotlib.lines import Line2D
        from matplotlib.patches import Patch

        kinds = [k for k in _STYLES if any(e.kind is k for e in data.edges)]
        # the legend of what is drawn: the roles of its nodes, the kinds of its edges
        roles = [r for r in _ROLE_NAMES if any(n.role is r for n in data.nodes)]
        handles: list[Any] = [Patch(facecolor=ROLE_COLOURS[r], edgecolor="#333333") for r in roles]
        labels = [_ROLE_NAMES[r] for r in roles]
        for k in kinds:
            ls, colour = _STYLES[k]
            handles.append(Line2D([0], [0], color=colour, linestyle=ls, linewidth=1.2))
            labels.append(_LEGEND[k])
        fig.legend(
            handles,
            labels,
            loc="upper center",
            bbox_to_anchor=(0.5, bottom),
            ncol=2,
            fontsize=FONT,
            frameon=False,
        )
        if path is not None:
            from smtplan.viz.save import save_figure

            save_figure(fig, path, caption=caption)
    return ax
