"""Fig. "Hierarchical Control Framework": the MCN -> RN -> supervisor flow, drawn from the supervisor's own modes.

The boxes, thresholds and timers are read from :mod:`followers.dnn.supervisor`
(its ``MODES`` and ``SupervisorParams`` defaults, and ``dnn-hierarchy-v2``'s
registered departures), so the figure cannot drift from the code.
"""

from __future__ import annotations

from dataclasses import fields

from eval.figures import save_figure, subplots
from paper_figs.common import Context, Result, md_table

NAME = "hierarchy"
TITLE = "Fig. Hierarchical Control Framework"


def _box(ax, x: float, y: float, text: str, colour: str) -> None:
    ax.text(x, y, text, ha="center", va="center", fontsize=8,
            bbox={"boxstyle": "round,pad=0.4", "fc": colour, "ec": "0.3"})


def _arrow(ax, a: tuple[float, float], b: tuple[float, float], label: str = "") -> None:
    ax.annotate("", xy=b, xytext=a, arrowprops={"arrowstyle": "->", "color": "0.25"})
    if label:
        ax.text((a[0] + b[0]) / 2, (a[1] + b[1]) / 2 + 0.02, label, fontsize=7, ha="center", color="0.2")


def build(ctx: Context) -> Result:
    """Draw the flow; tabulate every mode and threshold."""
    import followers
    from followers.dnn.supervisor import MODES, SupervisorParams

    p = SupervisorParams()
    v2 = dict(followers.spec("dnn-hierarchy-v2").kwargs.get("supervisor", {}))
    fig, ax = subplots(figsize=(10, 4.6))
    ax.set_xlim(0, 1)
    ax.set_ylim(-0.08, 1)
    ax.axis("off")
    _box(ax, 0.07, 0.55, "stereo frame\n6 x H x W", "#eeeeee")
    _box(ax, 0.25, 0.55, "MCN\npedestrian\nin view?", "#cfe2f3")
    _box(ax, 0.45, 0.82, "RN (CNN + LSTM,\n5 frames)\nsteering, throttle", "#d9ead3")
    _box(ax, 0.68, 0.82, f"{MODES[0]}\nRN drives", "#fff2cc")
    _box(ax, 0.45, 0.34, f"{MODES[1]}\n|RN steering| > {p.steering_threshold_rc:g} RC,\n"
                         f"<= {p.rn_search_max_s:g} s since seen", "#fff2cc")
    _box(ax, 0.68, 0.34, f"{MODES[2]}\ncircle at {p.sweep_steering_rc:g} RC steering,\n"
                         f"{p.sweep_throttle_rc:g} RC throttle", "#fff2cc")
    _box(ax, 0.68, 0.08, f"{MODES[3]}\nemergency stop after\n{p.sweep_timeout_s:g} s of sweeping", "#f4cccc")
    _box(ax, 0.9, 0.55, f"throttle: mean of\nlast {p.throttle_window} frames\n-> servo, ESC", "#eeeeee")
    _arrow(ax, (0.12, 0.55), (0.2, 0.55))
    _arrow(ax, (0.28, 0.62), (0.38, 0.78), "yes")
    _arrow(ax, (0.52, 0.82), (0.63, 0.82))
    _arrow(ax, (0.28, 0.48), (0.38, 0.38), "no")
    _arrow(ax, (0.55, 0.34), (0.6, 0.34), "else")
    _arrow(ax, (0.68, 0.27), (0.68, 0.15))
    _arrow(ax, (0.73, 0.78), (0.85, 0.6))
    _arrow(ax, (0.75, 0.38), (0.85, 0.5))
    if v2:
        ax.text(0.02, -0.06, f"dnn-hierarchy-v2 departures: {MODES[4]} (brake held up to "
                            f"{v2.get('hold_after_brake_s')} s when the pedestrian is lost while braking); a throttle "
                            f"below {v2.get('brake_below_rc')} RC brakes at once, bypassing the mean",
                fontsize=7, color="0.3")
    fig.tight_layout()
    path = save_figure(fig, ctx.out / "hierarchy.png")
    rows = [["parameter", "value (v1, the paper's loop)", "dnn-hierarchy-v2"]]
    for f in fields(p):
        rows.append([f.name, str(getattr(p, f.name)), str(v2.get(f.name, getattr(p, f.name)))])
    return Result([path], f"![hierarchy](hierarchy.png)\n\nModes: {', '.join(f'`{m}`' for m in MODES)}.\n\n"
                          + md_table(rows),
                  "MCN gates the RN; when the MCN loses the pedestrian the car follows the RN while it steers hard, "
                  "else sweeps a circle; 10 s of sweeping: emergency stop; throttle averaged over 10 frames.",
                  "Same loop; ours bounds `rn-search` to 1 s (the RN's 5-frame window forgets after 0.33 s) and "
                  "v2 adds the `hold` mode and the brake bypass, both off in v1.",
                  {"modes": list(MODES), "params": {f.name: getattr(p, f.name) for f in fields(p)}})
