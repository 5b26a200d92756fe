"""The figures of the experiments, drawn from the runs' records (never from a solver).

* ``fig1_network.png``: the paper's Figure 1, the network the planner builds in trial 1;
* ``fig2_world.png``: the simulated hospital with the robot's and Tom's paths in trial 1;
* ``fig3_trial1_timeline.png``, ``fig4_trial2_timeline.png``: the paper's Figures 3 and 4;
* ``timeline_<trial>.png``: the trials beyond the paper;
* ``weight_sweep.png``: the sleeping norm's weight against the behaviour chosen and its cost;
* ``trial1.gif``, ``trial2.gif``: the world and the growing timeline, frame by frame;

The only exception to "from records" is Figure 1, which is the plan of one moment: it is
computed by the planner first and then drawn.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from smtplan.viz.timeline import Bar, NormSpan, TimelineData, plot_timeline

__all__ = [
    "animate_trial",
    "plot_weight_sweep",
    "timeline_from_json",
    "world_figure",
]


def timeline_json(data: TimelineData) -> dict[str, Any]:
    """A timeline as plain data, as a run's record stores it (:func:`timeline_from_json`
    reads it back)."""
    return {
        "title": data.title,
        "rows": list(data.rows),
        "roles": list(data.roles),
        "now": data.now,
        "t_max": data.t_max,
        "horizon": data.horizon,
        "bars": [asdict(b) for b in data.bars],
        "violations": [asdict(v) for v in data.violations],
    }


def timeline_from_json(data: dict[str, Any], title: str | None = None) -> TimelineData:
    """Rebuild the :class:`TimelineData` stored in a run's record (see ``timeline_to_json``)."""
    bars = tuple(Bar(**b) for b in data["bars"])
    return TimelineData(
        title if title is not None else data["title"],
        tuple(data["rows"]),
        tuple(data["roles"]),
        bars,
        data["now"],
        data["t_max"],
        tuple(NormSpan(**v) for v in data.get("violations", ())),
        horizon=data.get("horizon"),
    )


def save_timeline(record: dict[str, Any], path: Path, title: str) -> Path:
    """Draw the timeline stored in one run's record."""
    plot_timeline(timeline_from_json(record["timeline"], title), path=path)
    return path


def _paths(
    record: dict[str, Any], until: int | None = None
) -> dict[str, list[tuple[float, float]]]:
    out: dict[str, list[tuple[float, float]]] = {}
    for t, body, x, y in record.get("trajectory", []):
        if until is not None and t > until:
            continue
        out.setdefault(body, []).append((x, y))
    return out


def world_figure(record: dict[str, Any], path: Path, title: str) -> Path:
    """The hospital with the paths of every body in one run."""
    from smtplan.sim.worldfile import load_world_config
    from smtplan.viz.worldmap import render_world

    paths = {k: v for k, v in _paths(record).items() if k in ("robot", "Tom")}
    render_world(
        path, load_world_config(), trajectories=paths, dpi=150, title=title, marker_legend=True
    )
    return path


def plot_weight_sweep(records: Sequence[dict[str, Any]], path: Path) -> Path:
    """Weight of the sleeping norm against the behaviour chosen and the price paid.

    Each bar is one run of trial 2 under soft norms: the norm's violation cost (red) when the
    robot speaks, or DisplayFollowMe's behaviour cost of 3 (blue) when it displays; the robot
    picks whichever is cheaper, so the price paid is ``min(weight, 3)``.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    rows = sorted(records, key=lambda r: r["trial"]["weights"].get("QuietNearSleepers", 0))
    weights = [r["trial"]["weights"].get("QuietNearSleepers", 0) for r in rows]
    spoke = [r["interaction"] == "RobotInteraction::FollowMe" for r in rows]
    violation = [r["violation_weight"] for r in rows]
    behaviour = [0 if s else 3 for s in spoke]
    fig, ax = plt.subplots(figsize=(7.5, 4.2), dpi=150)
    xs = list(range(len(rows)))
    ax.bar(xs, violation, color="#c0392b", label="norm violation cost (robot speaks)")
    ax.bar(
        xs, behaviour, bottom=violation, color="#2c7fb8", label="behaviour cost (robot displays)"
    )
    for x, s, v, b in zip(xs, spoke, violation, behaviour, strict=True):
        ax.text(x, v + b + 0.1, "FollowMe" if s else "Display", ha="center", fontsize=7.5)
    ax.set_xticks(xs)
    ax.set_xticklabels([str(w) for w in weights])
    ax.set_xlabel("weight of QuietNearSleepers under soft norms")
    ax.set_ylabel("cost paid in the run")
    ax.set_ylim(0, max([v + b for v, b in zip(violation, behaviour, strict=True)] + [3]) + 1)
    ax.set_title(
        "Trial 2 (John sleeps), soft norms: the robot speaks while the norm weighs "
        "less than displaying (cost 3)",
        fontsize=9,
    )
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def animate_trial(
    record: dict[str, Any], path: Path, title: str, *, step_ms: int = 2000, fps: int = 5
) -> Path:
    """A GIF of the world (paths so far, bodies) above the timeline growing with time."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    from smtplan.sim.worldfile import load_world_config
    from smtplan.viz.worldmap import draw_world

    config = load_world_config()
    full = timeline_from_json(record["timeline"], title)
    end = max(full.now, 1)
    times = list(range(0, end + 1, step_ms))
    if times[-1] != end:
        times.append(end)
    fig = plt.figure(figsize=(9, 8), dpi=80)
    ax_world = fig.add_axes((0.05, 0.52, 0.9, 0.44))
    ax_time = fig.add_axes((0.17, 0.06, 0.78, 0.40))

    def frame(i: int) -> list[Any]:
        t = times[i]
        ax_world.clear()
        ax_time.clear()
        paths = {k: v for k, v in _paths(record, t).items()}
        draw_world(
            config,
            ax_world,
            trajectories=paths,
            show_places=False,
            show_bodies=False,
            title=f"{title}: t = {t / 1000:.0f} s",
        )
        for body, pts in paths.items():
            if pts:
                x, y = pts[-1]
                colour = {"robot": "#2c3e50", "Tom": "#e67e22", "John": "#8e44ad"}.get(body, "k")
                ax_world.plot([x], [y], "o", color=colour, markersize=9)
        # what had happened by t: bars cut at t, windows planned by then, violations so far
        bars = tuple(
            replace(
                b,
                end=min(b.end, t),
                flex_start=None,
                planned_at=b.planned_at if _planned_by(b, t) else None,
                plan_start=b.plan_start if _planned_by(b, t) else None,
            )
            for b in full.bars
            if b.start <= t and b.status != "planned"
        )
        viols = tuple(replace(v, end=min(v.end, t)) for v in full.violations if v.start < t)
        frame_data = TimelineData(
            "", full.rows, full.roles, bars, t, full.t_max, viols, horizon=full.horizon
        )
        plot_timeline(frame_data, ax=ax_time)
        return []

    anim = FuncAnimation(fig, frame, frames=len(times), blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return path


def _planned_by(bar: Bar, t: int) -> bool:
    """Whether ``bar``'s window had been planned by time ``t``."""
    return bar.planned_at is not None and bar.planned_at <= t
