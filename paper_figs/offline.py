"""Fig. "MCN confusion matrix normalised by precision" and Fig. "Inference performance on test data of RN".

Both on the held-out split of a paper-protocol folder (``--data``), with the
shipped v1 networks (the paper's recipe); the confusion matrix clear, hazy
and together; the RN's four panels (pedestrian A/B x counter-clockwise /
clockwise), predicted against the driver's steering and throttle over one
held-out lap each, with the RMSE in % of range and the paper's 20% bar.
"""

from __future__ import annotations

import numpy as np

from eval.figures import save_figure, subplots
from paper_figs.common import Context, Result, md_table

PAPER_RMSE_BAR_PCT = 20.0


class Confusion:
    """The MCN's precision-normalised confusion matrices."""

    NAME = "mcn-confusion"
    TITLE = "Fig. MCN confusion matrix normalised by precision"

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        from eval.learning.offline_eval import confusion, draw_confusion, mcn_predictions, precision_normalised
        from eval.learning.samples import load_samples
        from followers.dnn.nets import load_mcn
        from followers.dnn.shipped import shipped

        data = ctx.require_data()
        net = load_mcn(shipped("mcn", "compact", "v1"))
        samples = load_samples(data, "classifier", "test", net.config.input_hw)
        predicted = mcn_predictions(net, samples)
        hazy = np.zeros(len(samples), bool)
        for k, entry in enumerate(samples.entries):
            hazy[samples.offsets[k]:samples.offsets[k + 1]] = entry["haze_per_m"] > 0
        fig, axes = subplots(1, 3, figsize=(11, 3.6))
        numbers, rows = {}, [["frames", "n", "accuracy", "precision (not in view, in view)"]]
        for ax, (label, mask) in zip(axes, (("all", np.ones(len(samples), bool)), ("clear", ~hazy),
                                            ("hazy", hazy))):
            matrix = confusion(samples.visible[mask], predicted[mask], 2)
            norm = precision_normalised(matrix)
            accuracy = float(np.trace(matrix) / max(matrix.sum(), 1))
            numbers[label] = {"counts": matrix.tolist(), "precision_normalised": norm.tolist(), "accuracy": accuracy}
            draw_confusion(ax, norm, matrix, fontsize=8)
            ax.set_title(f"{label}: {int(mask.sum())} frames, accuracy {100 * accuracy:.2f}%", fontsize=9)
            rows.append([label, str(int(mask.sum())), f"{100 * accuracy:.2f}%",
                         ", ".join("n/a" if np.isnan(v) else f"{v:.3f}" for v in np.diag(norm))])
        fig.tight_layout()
        path = save_figure(fig, ctx.out / "mcn-confusion.png")
        return Result([path], "![MCN confusion](mcn-confusion.png)\n\n" + md_table(rows),
                      "A confusion matrix normalised by precision on the test set (the figure's values are not "
                      "given in the text); the MCN 'can be trained to a very high degree of accuracy'.",
                      "Ours is on simulated frames of the same protocol (four standing positions, an empty view, "
                      "haze logs held out), so the absolute accuracy is not comparable with the real camera's.",
                      numbers)


class RnInference:
    """The RN's four panels."""

    NAME = "rn-inference"
    TITLE = "Fig. Inference performance on test data of RN"

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        from eval.learning.offline_eval import evaluate_rn
        from followers.dnn.nets import load_rn
        from followers.dnn.shipped import shipped

        data = ctx.require_data()
        result = evaluate_rn(load_rn(shipped("rn", "compact", "v1")), data)
        panels = [("A", "ccw", "(a) Pedestrian A: counter-clockwise"), ("A", "cw", "(b) Pedestrian A: clockwise"),
                  ("B", "ccw", "(c) Pedestrian B: counter-clockwise"), ("B", "cw", "(d) Pedestrian B: clockwise")]
        fig, axes = subplots(4, 2, figsize=(11, 9), squeeze=False)
        rows = [["panel", "lap", "frames", "steering RMSE", "throttle RMSE", "paper's bar"]]
        numbers = {}
        for (ped, direction, title), row in zip(panels, axes):
            lap = next((lap for lap in result["laps"] if lap["pedestrian"] == ped and lap["direction"] == direction),
                       None)
            if lap is None:
                raise ValueError(f"{data} has no held-out {direction} lap of pedestrian {ped}")
            s = lap["series"]
            numbers[title] = {k: lap[k] for k in ("file", "steering_rmse_pct", "throttle_rmse_pct")}
            for ax, name in ((row[0], "steering"), (row[1], "throttle")):
                ax.plot(s[f"recorded_{name}"], color="0.3", lw=1.0, label="driver")
                ax.plot(s[f"predicted_{name}"], color="tab:red", lw=1.0, label="RN")
                ax.set_title(f"{title}, {name}: RMSE {lap[f'{name}_rmse_pct']:.1f}% of range "
                             f"(bar {PAPER_RMSE_BAR_PCT:g}%)", fontsize=8)
                ax.tick_params(labelsize=7)
            rows.append([title, lap["file"], str(lap["frames"]), f"{lap['steering_rmse_pct']:.1f}%",
                         f"{lap['throttle_rmse_pct']:.1f}%", f"<= {PAPER_RMSE_BAR_PCT:g}%"])
        axes[0][0].legend(fontsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("frame of the held-out lap (15 Hz)", fontsize=8)
        fig.tight_layout()
        path = save_figure(fig, ctx.out / "rn-inference.png")
        return Result([path], "![RN inference](rn-inference.png)\n\n" + md_table(rows),
                      "Four panels (pedestrian A/B x counter-clockwise/clockwise) of predicted vs driver steering and "
                      "throttle on held-out laps; RMSE around 20% of range and below counts as success.",
                      "Our driver is the scripted expert (`expert-v1`, a human-like reaction delay and hand noise), "
                      "so the ground truth varies less between laps than a human's and the RMSE lands lower.",
                      numbers)


CONFUSION, RN_INFERENCE = Confusion(), RnInference()
