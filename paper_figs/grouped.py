"""Fig. "Grouped Convolutions" and Table "Comparing Grouped Convolutions with Conventional Convolutions".

The figure shows the actual grouped layer of the MCN (``paper`` size): its
P input channels split into G groups of P/G, each convolved on its own and
concatenated, with the layer's parameters and FLOPs against a standard
layer of the same shape.  The table is :func:`followers.dnn.summary.summary_rows`
(what ``ftl nets summary --json`` prints) beside the paper's.
"""

from __future__ import annotations

from eval.figures import save_figure, subplots
from paper_figs.common import Context, Result, md_table
from vehicle_model.extras import optional_imports


def _grouped_layer(size: str):
    """The MCN's grouped convolution and the spatial size of its output (read by a forward pass)."""
    with optional_imports(__name__):
        import torch

    from followers.dnn.config import preset
    from followers.dnn.nets import ClassifierNet
    from paper_figs.architecture import layer_table

    mcn, _ = preset(size)
    net = ClassifierNet(mcn).eval()
    layer = next(m for m in net.features if getattr(m, "groups", 1) > 1)
    rows = layer_table(net, torch.zeros(1, 6, *mcn.input_hw, dtype=torch.uint8))
    shape = next(r["shape"] for r in rows if r["layer"] == "Conv2d" and (r["groups"] or 1) > 1)
    return layer, (shape[1], shape[2])


def layer_counts(layer, hw: tuple[int, int]) -> dict[str, int]:
    """Parameters and FLOPs (2 per multiply-accumulate) of a conv layer and of its standard (groups 1) twin."""
    p, q, k, g = layer.in_channels, layer.out_channels, layer.kernel_size[0], layer.groups
    positions = hw[0] * hw[1]
    grouped = q * (p // g) * k * k + q
    standard = q * p * k * k + q
    return {"in": p, "out": q, "kernel": k, "groups": g, "params_grouped": grouped, "params_standard": standard,
            "flops_grouped": 2 * positions * q * (p // g) * k * k, "flops_standard": 2 * positions * q * p * k * k}


class GroupedFigure:
    """The grouping of the actual grouped layer."""

    NAME = "grouped-convolutions"
    TITLE = "Fig. Grouped Convolutions"

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        layer, hw = _grouped_layer("paper")
        c = layer_counts(layer, hw)
        g, per = c["groups"], c["in"] // c["groups"]
        fig, ax = subplots(figsize=(8, 3.4))
        ax.axis("off")
        ax.set_xlim(0, 10)
        ax.set_ylim(0, g + 1)
        colours = ["#cfe2f3", "#d9ead3", "#fff2cc", "#f4cccc", "#d9d2e9", "#fce5cd"]
        for i in range(g):
            y = g - i
            colour = colours[i % len(colours)]
            ax.text(1.2, y, f"channels {i * per}-{(i + 1) * per - 1}\n({per} of {c['in']})", ha="center",
                    va="center", fontsize=7, bbox={"fc": colour, "ec": "0.4"})
            ax.text(4.5, y, f"conv {c['kernel']}x{c['kernel']}\n{per} -> {c['out'] // g}", ha="center", va="center",
                    fontsize=7, bbox={"boxstyle": "round", "fc": colour, "ec": "0.4"})
            ax.annotate("", xy=(3.6, y), xytext=(2.2, y), arrowprops={"arrowstyle": "->"})
            ax.annotate("", xy=(7.0, (g + 1) / 2), xytext=(5.4, y), arrowprops={"arrowstyle": "->", "color": "0.5"})
        ax.text(8.2, (g + 1) / 2, f"concatenate\n{c['out']} channels", ha="center", va="center", fontsize=8,
                bbox={"fc": "#eeeeee", "ec": "0.4"})
        ax.set_title(f"MCN grouped layer (paper size), G = {g}: {c['params_grouped']:,} parameters and "
                     f"{c['flops_grouped'] / 1e6:.1f} MFLOPs vs {c['params_standard']:,} and "
                     f"{c['flops_standard'] / 1e6:.1f} MFLOPs as a standard convolution", fontsize=8)
        fig.tight_layout()
        path = save_figure(fig, ctx.out / "grouped-convolutions.png")
        return Result([path], "![grouped convolutions](grouped-convolutions.png)\n\n" + md_table([
            ["", "standard (G = 1)", f"grouped (G = {g})", "ratio"],
            ["parameters", f"{c['params_standard']:,}", f"{c['params_grouped']:,}",
             f"{c['params_grouped'] / c['params_standard']:.3f}"],
            ["FLOPs", f"{c['flops_standard']:,}", f"{c['flops_grouped']:,}",
             f"{c['flops_grouped'] / c['flops_standard']:.3f}"]]),
            "The input tensor's channels are split into G groups, each convolved separately and the outputs "
            "concatenated: the FLOPs of the layer drop by G.",
            f"Same construction; the weights drop by G = {g} (biases aside), as the paper says of the FLOPs.", c)


class GroupedTable:
    """Parameters and FLOPs, groups 1 vs 4, beside the paper's."""

    NAME = "grouped-table"
    TITLE = "Table. Comparing Grouped Convolutions with Conventional Convolutions"

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        from followers.dnn.summary import summary_rows

        rows = summary_rows("paper") + summary_rows("compact")
        table = [["net", "size", "input", "params G1", "params G4", "reduction", "paper", "FLOPs G1", "FLOPs G4",
                  "reduction", "paper"]]
        for r in rows:
            table.append([r["network"], r["size"], f"{r['input_hw'][0]}x{r['input_hw'][1]}",
                          f"{r['params_standard']:,}", f"{r['params_grouped']:,}", f"{-r['params_pct']:.2f}%",
                          f"{-r['paper_params_pct']:.2f}%", f"{r['flops_standard'] / 1e6:,.1f}M",
                          f"{r['flops_grouped'] / 1e6:,.1f}M", f"{-r['flops_pct']:.2f}%",
                          f"{-r['paper_flops_pct']:.2f}%"])
        (ctx.out / "grouped-table.md").write_text(md_table(table) + "\n")
        return Result([ctx.out / "grouped-table.md"], md_table(table),
                      md_table([["", "standard", "grouped", "% reduction"],
                                ["RN parameters", "2.23M", "1.79M", "19.84"], ["RN FLOPs", "3.95B", "3.66B", "7.36"],
                                ["MCN parameters", "5.20K (520K)", "4.93K (493K)", "5.31"],
                                ["MCN FLOPs", "200M", "186M", "7.06"]]),
                      "The paper size was chosen to land its parameter savings on the paper's exactly; the FLOP "
                      "savings depend on where the grouped layer sits and on the input size, which the paper does "
                      "not give.", {"rows": rows})


FIGURE, TABLE = GroupedFigure(), GroupedTable()
