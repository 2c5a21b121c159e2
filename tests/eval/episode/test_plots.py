"""The episode plot draws the scene's clutter (saved with the trajectory), and the report's curves are told apart."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

from matplotlib.patches import Circle  # noqa: E402

import followers  # noqa: E402
from eval.episode.plots import draw_clutter  # noqa: E402
from eval.episode.runner import run_episode  # noqa: E402
from eval.episode.scenarios import get_scenario  # noqa: E402
from eval.episode.trajectory import Trajectory  # noqa: E402
from eval.figures import line_style, subplots  # noqa: E402


def test_the_trajectory_keeps_the_scenes_clutter_through_a_file(tmp_path):
    scenario = get_scenario("lap-ccw-12")
    assert scenario.clutter
    traj = run_episode(followers.make("expert-v1"), scenario, seed=0)
    back = Trajectory.load(traj.save(tmp_path / "t.npz"))
    assert back.clutter == tuple(scenario.clutter)


def test_every_pole_cone_and_wall_is_drawn_in_its_colour():
    clutter = get_scenario("lap-ccw-12").clutter
    fig, ax = subplots()
    draw_clutter(ax, clutter)
    poles = [c for c in clutter if c.kind == "pole"]
    discs = [p for p in ax.patches if isinstance(p, Circle)]
    assert len(discs) == len(poles)
    assert [tuple(round(v * 255) for v in d.get_facecolor()[:3]) for d in discs] == [p.rgb for p in poles]
    lines = [line for line in ax.lines if line.get_label().startswith("_")]
    assert len(lines) == sum(c.kind in ("cone", "wall") for c in clutter)
    assert any("clutter" in line.get_label() for line in ax.lines)


def test_fourteen_followers_get_fourteen_different_styles():
    styles = [tuple(sorted(line_style(i).items())) for i in range(14)]
    assert len(set(styles)) == 14


def test_the_safety_filters_interventions_are_drawn_where_the_car_was():
    import numpy as np

    from eval.episode.plots import draw_interventions

    traj = run_episode(followers.make("pid-gap-v1"), get_scenario("stand-3"), 0, safety="ttc")
    action = np.zeros(len(traj), dtype=np.int8)
    action[[5, 6, 20]] = [1, 1, 2]  # what the arrays say is what is drawn
    marked = Trajectory(traj.columns, traj.follower_id, traj.scenario_id, 0, traj.modes, traj.target_gap_m,
                        traj.success_kind, traj.pedestrian_id, traj.config, safety_mode="ttc",
                        safety={**traj.safety, "action": action})
    fig, ax = subplots()
    draw_interventions(ax, marked)
    drawn = {line.get_label(): line for line in ax.lines}
    assert list(drawn["safety: throttle cut"].get_xdata()) == list(traj.vehicle_x[[5, 6]])
    assert list(drawn["safety: brake"].get_xdata()) == [traj.vehicle_x[20]]
    fig, ax = subplots()
    draw_interventions(ax, run_episode(followers.make("pid-gap-v1"), get_scenario("stand-3"), 0))
    assert not ax.lines  # no filter: nothing drawn
