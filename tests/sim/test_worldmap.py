"""The world map draws rooms, walls, furniture, bodies and trajectories without stepping."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from smtplan.sim.layout import WorldConfig
from smtplan.sim.world import SimWorld
from smtplan.viz.worldmap import draw_world, render_world


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


def test_render_the_default_world_to_png(hospital: WorldConfig, tmp_path: Path) -> None:
    out = render_world(tmp_path / "map.png", hospital, size=(8.0, 4.0), dpi=50)
    assert png_size(out) == (400, 200)


def test_draw_a_world_with_trajectories_without_stepping_it(
    hospital: WorldConfig, tmp_path: Path
) -> None:
    import matplotlib.pyplot as plt

    world = SimWorld(hospital, seed=0)
    world.advance_to(5000)
    steps = world.steps
    fig, ax = plt.subplots(figsize=(6, 3), dpi=80)
    try:
        assert draw_world(world, ax, trajectories=world.trajectories(), title="t") is ax
        labels = {t.get_text() for t in ax.texts}
        assert {"Bedroom", "Corridor", "School", "robot", "Tom", "John"} <= labels
        assert len(ax.get_legend().get_texts()) == 3
        fig.savefig(tmp_path / "map.png")
    finally:
        plt.close(fig)
    assert world.steps == steps
    assert png_size(tmp_path / "map.png") == (480, 240)


def test_draw_trajectories_from_a_csv(hospital: WorldConfig, tmp_path: Path) -> None:
    world = SimWorld(hospital, seed=0)
    world.advance_to(3000)
    csv = world.write_trajectory_csv(tmp_path / "trajectory.csv")
    out = render_world(tmp_path / "map.png", hospital, trajectories=csv, show_places=False)
    width, height = png_size(out)
    assert width == 700 and 250 < height < 500  # 7 in wide at 100 dpi: print size
    # and as vector graphics beside it
    assert out.with_suffix(".pdf").stat().st_size > 1000
    assert out.with_suffix(".svg").stat().st_size > 1000
