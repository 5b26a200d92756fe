"""A plan's constraint network as a graph, like the paper's Figure 1.

Nodes are activities (``Variable::Value`` with their flexible start), placed in layers by role
(sensors at the bottom, inferred contexts above them, robot behaviours on top) and, within a
layer, by earliest start.  Edges are the network's Allen constraints, labelled with their type
(the ones the state-variable scheduler or a norm posted are dotted), and the requirement links
of operators ("requires"), dashed.  :func:`network_from_plan` extracts the data,
:func:`plot_network` draws it; plotting never solves.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from smtplan.viz.timeline import ROLE_COLOURS

__all__ = ["NetworkData", "network_from_plan", "plot_network"]

_LAYER = {"sensor": 0, "undeclared": 1, "context": 1, "actuator": 2}


@dataclass(frozen=True)
class NetworkData:
    """Nodes ``(id, label, role, est, lst)`` and edges ``(from, to, label, kind)``."""

    title: str
    nodes: tuple[tuple[int, str, str, int, int | None], ...]
    edges: tuple[tuple[int, int, str, str], ...]


def network_from_plan(
    plan: Any, title: str = "", *, variables: set[str] | None = None
) -> NetworkData:
    """The graph of a plan's activities, constraints and requirement links."""
    keep = {a.id for a in plan.activities if variables is None or a.ref.variable in variables}
    nodes = tuple(
        (a.id, f"{a.ref.variable}::{a.ref.value}", a.role.value, a.start[0] or 0, a.start[1])
        for a in plan.activities
        if a.id in keep
    )
    edges: list[tuple[int, int, str, str]] = []
    seen: set[tuple[int, int, str]] = set()
    for c in plan.constraints:
        if c.to is None or c.frm not in keep or c.to not in keep:
            continue
        kind = "ordering" if c.why.kind in ("scheduler", "norm", "resource") else "constraint"
        key = (c.frm, c.to, c.spec.type)
        if key in seen:
            continue
        seen.add(key)
        edges.append((c.frm, c.to, c.spec.type, kind))
    for a in plan.activities:
        if a.id not in keep:
            continue
        for _, target in a.links:
            if target in keep and target != a.id:
                edges.append((a.id, target, "requires", "requires"))
    return NetworkData(title, nodes, tuple(edges))


def _layout(data: NetworkData) -> dict[int, tuple[float, float]]:
    layers: dict[int, list[tuple[int, int, int]]] = {}
    for nid, _, role, est, _lst in data.nodes:
        layers.setdefault(_LAYER.get(role, 1), []).append((est, nid, nid))
    pos: dict[int, tuple[float, float]] = {}
    for layer, items in layers.items():
        items.sort()
        n = len(items)
        for i, (_, _, nid) in enumerate(items):
            x = (i + 0.5) / n if n else 0.5
            # stagger crowded layers so labels do not collide
            y = layer * 1.0 + (0.22 if (n > 3 and i % 2) else 0.0)
            pos[nid] = (x * 10.0, y * 2.2)
    return pos


def plot_network(data: NetworkData, ax: Any = None, path: str | Path | None = None) -> Any:
    """Draw the network on ``ax`` (or a new figure saved to ``path``)."""
    import matplotlib

    if ax is None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyArrowPatch

    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(11, 6.5), dpi=150)
    else:
        fig = ax.figure
    pos = _layout(data)
    styles = {
        "constraint": ("-", "#333333"),
        "ordering": (":", "#c0392b"),
        "requires": ("--", "#7f8c8d"),
    }
    for a, b, label, kind in data.edges:
        if a not in pos or b not in pos:
            continue
        (x0, y0), (x1, y1) = pos[a], pos[b]
        ls, colour = styles[kind]
        rad = 0.18 if kind == "requires" else -0.12
        arrow = FancyArrowPatch(
            (x0, y0),
            (x1, y1),
            arrowstyle="-|>",
            mutation_scale=12,
            linestyle=ls,
            color=colour,
            linewidth=1.1,
            shrinkA=30,
            shrinkB=30,
            connectionstyle=f"arc3,rad={rad}",
        )
        ax.add_patch(arrow)
        mx, my = (x0 + x1) / 2, (y0 + y1) / 2 + (0.25 if kind == "requires" else -0.1)
        ax.text(
            mx,
            my,
            label,
            fontsize=7.5,
            color=colour,
            ha="center",
            va="center",
            bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
        )
    for nid, label, role, est, lst in data.nodes:
        x, y = pos[nid]
        hi = "INF" if lst is None else f"{lst / 1000:g}"
        text = f"{label}\nstart [{est / 1000:g}, {hi}] s"
        ax.text(
            x,
            y,
            text,
            ha="center",
            va="center",
            fontsize=8,
            bbox={
                "boxstyle": "round,pad=0.4",
                "fc": ROLE_COLOURS.get(role, "#dddddd"),
                "ec": "#333333",
            },
        )
    ax.set_xlim(-0.8, 10.8)
    ys = [p[1] for p in pos.values()] or [0.0]
    ax.set_ylim(min(ys) - 1.0, max(ys) + 1.0)
    ax.axis("off")
    if data.title:
        ax.set_title(data.title, fontsize=11)
    if own:
        from matplotlib.lines import Line2D

        handles = [Line2D([0], [0], color=c, linestyle=ls) for ls, c in styles.values()]
        ax.legend(
            handles,
            ["Allen constraint", "scheduler / norm ordering", "requires"],
            loc="lower right",
            fontsize=8,
            frameon=False,
        )
        fig.tight_layout()
        if path is not None:
            fig.savefig(path)
            plt.close(fig)
    return ax
