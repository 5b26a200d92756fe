"""The figures of the experiments, drawn from the runs' records (never from a solver).

* ``fig1_network``: the paper's Figure 1, the network the planner builds in trial 1;
* ``fig2_world``: the simulated hospital with the robot's and Tom's paths in trial 1;
* ``fig3_trial1_timeline``, ``fig4_trial2_timeline``: the paper's Figures 3 and 4;
* ``timeline_<trial>``: the trials beyond the paper;
* ``weight_sweep``: the sleeping norm's weight against the behaviour chosen and its cost;
* ``trial1.gif``, ``trial2.gif``: the world and the timeline as recorded at each moment (and
  the last frame as a still).

Every figure is written as PNG, PDF and SVG with its caption beside it (``<stem>.md``,
:mod:`smtplan.viz.save`); the captions are made here, from the same records, and the README's
table of figures is made from the caption files (:func:`update_readme_figures`).  The images
carry no title.  The only exception to "from records" is Figure 1, which is the plan of one
moment: it is computed by the planner first and then drawn.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from smtplan.viz.palette import COST_COLOURS
from smtplan.viz.save import read_caption, save_figure, write_caption
from smtplan.viz.timeline import Bar, NormSpan, TimelineData, fmt_seconds, plot_timeline

__all__ = [
    "animate_trial",
    "animation_caption",
    "figure1",
    "plot_weight_sweep",
    "readme_figures",
    "timeline_caption",
    "timeline_figure",
    "timeline_from_json",
    "timeline_json",
    "update_readme_figures",
    "weight_sweep_caption",
    "world_caption",
    "world_figure",
]

#: how to read a timeline figure, the end of every timeline caption
HOW_TO_READ = (
    "One row per variable: sensor readings light blue, inferred contexts yellow, robot "
    "behaviours green (a colour-blind-safe scheme). Behind each behaviour a light band is its "
    "window when it was first planned, from its earliest start (the tick) to its latest end "
    "(▸: beyond the axis); a dotted stretch is "
    "where an inference's start is only known within bounds; a failed behaviour is outlined in "
    "red; norm violations are on the Violations row at the times they happened, and hatched in "
    "red on the behaviour that broke the norm. The dashed line is now, the end of the run. A "
    "label too long for its bar stands beside or above it, or is a number with the label in the "
    "key under the legend."
)


# -- the records' data ------------------------------------------------------------------------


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
    """Rebuild the :class:`TimelineData` stored in a run's record (see :func:`timeline_json`)."""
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


def _paths(
    record: dict[str, Any], until: int | None = None
) -> dict[str, list[tuple[float, float]]]:
    out: dict[str, list[tuple[float, float]]] = {}
    for t, body, x, y in record.get("trajectory", []):
        if until is not None and t > until:
            continue
        out.setdefault(body, []).append((x, y))
    return out


def _world(record: dict[str, Any], root: Path | None = None) -> Any:
    """The world a run was made in (its scenario's world file, or the built-in hospital)."""
    from smtplan.sim.worldfile import load_world_config

    world_file = record.get("world_file")
    if world_file is None:
        return load_world_config()
    return load_world_config(Path(world_file) if root is None else root / world_file)


# -- captions -----------------------------------------------------------------------------------


def _s(ms: int | None) -> str:
    """Milliseconds as seconds with one decimal for captions (``20.4 s``, ``45 s``)."""
    if ms is None:
        return "∞"
    return f"{ms / 1000:.1f}".removesuffix(".0") + " s"


def _short(ref: str) -> str:
    return ref.split("::", 1)[-1]


def _readings(data: TimelineData, sensors: Sequence[str]) -> str:
    """The drawn readings of some sensors: ``ChildLocation Bedroom from 0 s, ...``."""
    parts = []
    for sensor in sensors:
        bars = data.on(sensor)
        if bars:
            values = ", ".join(f"{b.value} from {_s(b.start)}" for b in bars)
            parts.append(f"{sensor} {values}")
    return "; ".join(parts)


def _scripted(record: dict[str, Any]) -> str:
    """The readings the scenario file scripts (what ``run`` without ``--sim`` replays)."""
    parts = []
    for sensor, readings in record.get("scripted_readings", {}).items():
        values = ", ".join(f"{value} at {_s(t)}" for t, value in readings)
        parts.append(f"{sensor} {values}")
    return "; ".join(parts)


def _behaviours(record: dict[str, Any]) -> str:
    """The dispatched behaviours in order, consecutive failed attempts counted."""
    failed = list(record.get("failed", []))
    runs: list[list[Any]] = []  # [value, failed, count]
    for ref in record["dispatched"]:
        lost = ref in failed
        if lost:
            failed.remove(ref)
        if runs and runs[-1][:2] == [_short(ref), lost]:
            runs[-1][2] += 1
        else:
            runs.append([_short(ref), lost, 1])
    out = [
        f"{value}{f' ×{n}' if n > 1 else ''}{' (failed)' if lost else ''}"
        for value, lost, n in runs
    ]
    return ", ".join(out) if out else "none"


def _violations(data: TimelineData) -> str:
    if not data.violations:
        return "No norm was violated."
    parts = []
    for v in data.violations:
        paid = ""
        if v.weight is not None:
            paid = f", weight {v.weight}" + ("" if v.mode == "soft" else f", not paid ({v.mode})")
        parts.append(f"{v.norm} by {_short(v.activity)} from {_s(v.start)} to {_s(v.end)}{paid}")
    return f"Norm violations: {'; '.join(parts)}."


def timeline_caption(record: dict[str, Any], lead: str) -> str:
    """A timeline figure's caption: ``lead``, the run (scenario, domain, norms, seed), what the
    robot did, the sensors' readings as the simulated world reported them next to those the
    scenario file scripts, the violations, and how to read the figure."""
    data = timeline_from_json(record["timeline"])
    trial = record["trial"]
    sensors = [r for r, role in zip(data.rows, data.roles, strict=True) if role == "sensor"]
    domain = trial["domain"] or record.get("domain_file") or record["domain"]
    parts = [
        f"{lead} Scenario `{trial['scenario']}` ({record.get('description') or record['scenario']})"
        f", domain `{domain}`, {record['norms']} norms, run with `--sim` in the simulated world "
        f"(seed {trial['seed']}) until the episode was over at {_s(record['sim_time_ms'])}.",
        f"The robot's behaviours, in order: {_behaviours(record)}.",
        _violations(data),
        f"The sensor readings are those the simulated world reported ({_readings(data, sensors)}),"
        f" not the times the scenario file scripts ({_scripted(record)}), which only "
        "`smtplan run` without `--sim` replays.",
        HOW_TO_READ,
    ]
    return " ".join(p for p in parts if p)


# -- the figures --------------------------------------------------------------------------------


def timeline_figure(
    record: dict[str, Any], path: Path, caption: str, title: str | None = None
) -> Path:
    """Draw the timeline stored in one run's record, with its caption."""
    plot_timeline(timeline_from_json(record["timeline"], title or ""), path=path, caption=caption)
    return path.with_suffix(".png")


def world_figure(
    record: dict[str, Any], path: Path, caption: str, title: str | None = None
) -> Path:
    """The world of one run with the paths of the robot and of the child it talks to."""
    from smtplan.viz.worldmap import render_world

    config = _world(record)
    keep = {"robot", config.tom.name} if config.tom is not None else {"robot"}
    paths = {k: v for k, v in _paths(record).items() if k in keep}
    return render_world(
        path,
        config,
        trajectories=paths,
        dpi=150,
        title=title,
        marker_legend=True,
        caption=caption,
    )


def world_caption(record: dict[str, Any]) -> str:
    """Figure 2's caption: the world and whose paths are drawn."""
    config = _world(record)
    where = record.get("world_file") or "smtplan/data/hospital_world.toml"
    rooms = ", ".join(config.room_names)
    who = "the robot's" + (f" and {config.tom.name}'s" if config.tom is not None else "")
    return (
        f"The simulated world of `{record['trial']['scenario']}` (`{where}`: {rooms}; the "
        "counterpart of the paper's PEIS home, doorways dotted) with "
        f"{who} paths in the run (seed {record['trial']['seed']}; a circle where a path starts, "
        "a square where it ends). The bodies are drawn where they started; the crosses are the "
        "world file's named places, the dashed outline the follower's play area."
    )


def figure1(root: Path, scenario: str, path: Path, at_ms: int = 2000) -> Path:
    """The paper's Figure 1: the network the planner builds for a scenario at ``at_ms``.

    ``scenario`` is the scenario file's path relative to the checkout ``root``.

    The caption is made from the drawn network (``network_caption``): the paper's Figure 1
    also has the robot speak *during* the child's stay in the bedroom, but ``hospital.ddl``
    (the paper's operators) relates FollowMe to that stay only through its requirement
    SkippingSchool, so no such constraint is drawn or claimed.
    """
    from smtplan.planning.snapshot import problem_at
    from smtplan.planning.solve import plan
    from smtplan.scenario.loader import load_scenario
    from smtplan.viz.network import network_caption, network_from_plan, plot_network

    loaded = load_scenario(root / scenario)
    data = network_from_plan(plan(problem_at(loaded, at_ms)))
    domain = Path(loaded.domain.source).resolve().relative_to(root.resolve()).as_posix()
    caption = (
        f"The paper's Figure 1: the constraint network the planner builds at {_s(at_ms)} in "
        f"`{scenario}` ({loaded.description}), domain `{domain}`, once the robot has a plan. "
        "Nodes are "
        "activities with the bounds of their start and duration, placed by role (sensor "
        "readings at the bottom, inferred contexts, robot behaviours on top); solid arrows are "
        "Allen constraints R(A, B) from A to B, dashed ones requirement links of operators with "
        "no temporal relation. "
        + " ".join(network_caption(data).split("\n"))
        + " Unlike the paper's figure, nothing makes FollowMe happen *during* the child's stay in"
        " the bedroom: the paper's operators tie the two only through SkippingSchool."
    )
    plot_network(data, path=path, caption=caption)
    return path.with_suffix(".png")


def plot_weight_sweep(
    records: Sequence[dict[str, Any]], path: Path, caption: str | None = None
) -> Path:
    """Weight of the sleeping norm against the behaviour chosen and the price paid.

    Each bar is one run of trial 2 under soft norms: the norm's violation cost (red) when the
    robot speaks, or the behaviour cost it paid (blue) when it displays; the robot picks
    whichever is cheaper.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    rows = sorted(records, key=lambda r: r["trial"]["weights"].get("QuietNearSleepers", 0))
    weights = [r["trial"]["weights"].get("QuietNearSleepers", 0) for r in rows]
    spoke = [r["interaction"] == "RobotInteraction::FollowMe" for r in rows]
    violation = [r["violation_weight"] for r in rows]
    behaviour = [r["behaviour_cost"] for r in rows]
    fig = Figure(figsize=(7.0, 3.6), dpi=150)
    FigureCanvasAgg(fig)
    ax = fig.subplots()
    xs = list(range(len(rows)))
    # the legend of what is drawn: a bar series only where some run paid that cost
    if any(violation):
        ax.bar(
            xs,
            violation,
            color=COST_COLOURS["violation"],
            label="norm violation cost (robot speaks)",
        )
    if any(behaviour):
        ax.bar(
            xs,
            behaviour,
            bottom=violation,
            color=COST_COLOURS["behaviour"],
            label="behaviour cost (robot displays)",
        )
    for x, s, v, b in zip(xs, spoke, violation, behaviour, strict=True):
        ax.text(x, v + b + 0.1, "FollowMe" if s else "Display", ha="center", fontsize=9)
    ax.set_xticks(xs)
    ax.set_xticklabels([str(w) for w in weights], fontsize=9)
    ax.tick_params(axis="y", labelsize=9)
    ax.set_xlabel("weight of QuietNearSleepers under soft norms", fontsize=9)
    ax.set_ylabel("cost paid in the run", fontsize=9)
    top = max([v + b for v, b in zip(violation, behaviour, strict=True)] + [1])
    ax.set_ylim(0, int(top) + 1)
    ax.set_yticks(range(int(top) + 2))
    ax.legend(fontsize=9, loc="upper left", frameon=False)
    fig.tight_layout()
    save_figure(fig, path, caption=caption)
    return path.with_suffix(".png")


def weight_sweep_caption(records: Sequence[dict[str, Any]]) -> str:
    """What the sweep shows, from its runs: where the robot stops speaking."""
    rows = sorted(records, key=lambda r: r["trial"]["weights"].get("QuietNearSleepers", 0))
    spoke = [
        r["trial"]["weights"].get("QuietNearSleepers", 0)
        for r in rows
        if r["interaction"] == "RobotInteraction::FollowMe"
    ]
    shown = [
        r["trial"]["weights"].get("QuietNearSleepers", 0)
        for r in rows
        if r["interaction"] == "RobotInteraction::DisplayFollowMe"
    ]
    costs = sorted({r["behaviour_cost"] for r in rows if r["behaviour_cost"]})
    cost = f" (cost {', '.join(map(str, costs))})" if costs else ""
    first = rows[0]
    return (
        f"Trial 2 (John sleeps) under soft norms, `{first['trial']['scenario']}` on "
        f"`{first['trial']['domain']}` in the simulated world, once for each weight of the "
        "norm QuietNearSleepers: the cost each run paid, the norm's weight where the robot spoke "
        f"next to the sleeping John (red) or the behaviour cost of DisplayFollowMe{cost} where it "
        "displayed instead (blue). The robot spoke at weights "
        f"{', '.join(map(str, spoke)) or 'none'} and displayed at "
        f"{', '.join(map(str, shown)) or 'none'}: it speaks while the norm weighs less than "
        "displaying costs."
    )


def animate_trial(
    record: dict[str, Any],
    path: Path,
    title: str = "",
    *,
    step_ms: int = 2000,
    fps: int = 5,
    caption: str | None = None,
) -> Path:
    """A GIF of the world (paths so far, bodies) above the timeline as recorded at each frame.

    The frames are those the run's record keeps (``frames``: the executive's record every
    ``frame_ms`` of the run, :func:`~smtplan.app.experiments.trials.run_trial`), one every
    ``step_ms`` and the last one, so each shows what was known and planned at its moment.  The
    last frame is also written as a still (PNG, PDF, SVG) with the GIF's stem.
    """
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from smtplan.viz.worldmap import draw_bodies, draw_world

    config = _world(record)
    stored = record.get("frames") or [record["timeline"]]
    frames = [f for f in stored if f["now"] % step_ms == 0]
    if not frames or frames[-1]["now"] != stored[-1]["now"]:
        frames.append(stored[-1])
    # one time axis for every frame, the whole run's, so that the animation does not rescale
    t_max = max(f["t_max"] for f in frames)
    # 7 in wide, as every figure (the last frame is also a still for a paper)
    fig = Figure(figsize=(7, 7.2), dpi=100)
    FigureCanvasAgg(fig)
    ax_world = fig.add_axes((0.1, 0.55, 0.86, 0.4))
    ax_time = fig.add_axes((0.2, 0.06, 0.77, 0.4))

    def frame(i: int) -> list[Any]:
        data = replace(timeline_from_json(frames[i], ""), t_max=t_max)
        t = data.now
        ax_world.clear()
        ax_time.clear()
        paths = _paths(record, t)
        moment = f"t = {fmt_seconds(t)} s"
        draw_world(
            config,
            ax_world,
            trajectories=paths,
            show_places=False,
            show_bodies=False,
            title=f"{title}: {moment}" if title else moment,
            legend=False,
        )
        draw_bodies(config, ax_world, {b: pts[-1] for b, pts in paths.items() if pts})
        plot_timeline(data, ax=ax_time)
        return []

    anim = FuncAnimation(fig, frame, frames=len(frames), blit=False)
    anim.save(str(path), writer=PillowWriter(fps=fps), dpi=100)
    frame(len(frames) - 1)
    save_figure(fig, path.with_suffix(".png"))
    if caption is not None:
        write_caption(path, caption)
    return path


def animation_caption(record: dict[str, Any], lead: str, step_ms: int) -> str:
    """What a trial's animation shows."""
    return (
        f"{lead} as an animation, one frame every {_s(step_ms)} of simulated time: the "
        "simulated world with the paths so far and the bodies where they are, above the "
        "time-lines as the executive had recorded them at that moment (steps planned and not "
        "started yet are hatched, where they were to start). The last frame is also a still "
        f"(`{record['trial']['name'].split('-')[0]}.png`, `.pdf`, `.svg`). " + HOW_TO_READ
    )


# -- the README's table of figures ------------------------------------------------------------

_START, _END = "<!-- figures:start -->", "<!-- figures:end -->"


def readme_figures(figures: Sequence[Path], base: Path) -> str:
    """The README's table of figures: each image (relative to ``base``) with its caption."""
    lines = ["| figure | caption |", "|---|---|"]
    for figure in figures:
        rel = figure.relative_to(base).as_posix()
        caption = " ".join((read_caption(figure) or "").split()).replace("|", "\\|")
        lines.append(f"| ![]({rel}) | `{rel}`: {caption} |")
    return "\n".join(lines)


def update_readme_figures(readme: Path, figures: Sequence[Path]) -> None:
    """Replace the README's table of figures (between its markers) with the captions now."""
    if not readme.is_file():
        return
    text = readme.read_text(encoding="utf-8")
    if _START not in text or _END not in text:
        return
    head, rest = text.split(_START, 1)
    _, tail = rest.split(_END, 1)
    table = readme_figures(figures, readme.parent)
    readme.write_text(f"{head}{_START}\n{table}\n{_END}{tail}", encoding="utf-8")
