"""Figs. "MCN Architecture" and "RN Architecture": layer diagrams generated from the ``nn.Module`` objects.

Each layer's type, kernel, stride, groups, output shape and parameter count
are read off the network by forward hooks on one input, for both sizes
(``compact``, the shipped one, and ``paper``).
"""

from __future__ import annotations

from typing import Any

from eval.figures import save_figure, subplots
from paper_figs.common import Context, Result, md_table
from vehicle_model.extras import optional_imports

SIZES = ("compact", "paper")


def _first(module: Any, *names: str) -> Any:
    return next((getattr(module, n) for n in names if hasattr(module, n)), None)


def layer_table(net: Any, example: Any) -> list[dict[str, Any]]:
    """Every leaf layer of ``net`` in call order: type, kernel, stride, groups, output shape, parameters."""
    with optional_imports(__name__):
        import torch

    rows: list[dict[str, Any]] = []

    def hook(module: Any, _inputs: Any, output: Any) -> None:
        out = output[0] if isinstance(output, tuple) else output
        rows.append({
            "layer": type(module).__name__,
            "kernel": getattr(module, "kernel_size", None), "stride": getattr(module, "stride", None),
            "groups": getattr(module, "groups", None),
            "in": _first(module, "in_channels", "in_features", "input_size"),
            "out": _first(module, "out_channels", "out_features", "hidden_size"),
            "shape": tuple(out.shape[1:]),
            "params": sum(p.numel() for p in module.parameters(recurse=False)),
        })

    leaves = [m for m in net.modules() if not list(m.children())]
    handles = [m.register_forward_hook(hook) for m in leaves]
    try:
        with torch.no_grad():
            net(example)
    finally:
        for h in handles:
            h.remove()
    return rows


def _label(row: dict[str, Any]) -> str:
    kind = row["layer"]
    if kind == "Conv2d":
        k, s = row["kernel"], row["stride"]
        text = f"conv {k[0]}x{k[1]}/{s[0]}\n{row['in']}->{row['out']}"
        return text + (f"\ngroups {row['groups']}" if row["groups"] and row["groups"] > 1 else "")
    if kind == "MaxPool2d":
        return f"max-pool {row['kernel']}"
    if kind == "Linear":
        return f"dense\n{row['in']}->{row['out']}"
    if kind == "LSTM":
        return f"LSTM\n{row['in']}->{row['out']}"
    if kind == "AdaptiveAvgPool2d":
        return "avg-pool"
    return kind.lower()


def _draw(rows: list[dict[str, Any]], title: str, path) -> Any:
    shown = [r for r in rows if r["layer"] not in ("ReLU",)]
    fig, ax = subplots(figsize=(max(8.0, 1.05 * len(shown)), 2.6))
    ax.axis("off")
    ax.set_xlim(-0.5, len(shown) - 0.5)
    ax.set_ylim(0, 1)
    colours = {"Conv2d": "#cfe2f3", "MaxPool2d": "#eeeeee", "Linear": "#d9ead3", "LSTM": "#fff2cc"}
    for i, r in enumerate(shown):
        colour = "#f4cccc" if r["layer"] == "Conv2d" and (r["groups"] or 1) > 1 else colours.get(r["layer"], "#ffffff")
        ax.text(i, 0.62, _label(r), ha="center", va="center", fontsize=7,
                bbox={"boxstyle": "round,pad=0.3", "fc": colour, "ec": "0.4"})
        ax.text(i, 0.2, "x".join(str(v) for v in r["shape"]) + f"\n{r['params']:,} p", ha="center", fontsize=6,
                color="0.3")
        if i:
            ax.annotate("", xy=(i - 0.42, 0.62), xytext=(i - 0.58, 0.62), arrowprops={"arrowstyle": "->"})
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    return save_figure(fig, path)


def _build(ctx: Context, network: str) -> Result:
    with optional_imports(__name__):
        import torch

    from followers.dnn.config import preset
    from followers.dnn.nets import ClassifierNet, RegressionNet

    files, sections, numbers = [], [], {}
    for size in SIZES:
        mcn, rn = preset(size)
        net: torch.nn.Module
        if network == "MCN":
            net, example = ClassifierNet(mcn).eval(), torch.zeros(1, 6, *mcn.input_hw, dtype=torch.uint8)
        else:
            net = RegressionNet(rn).eval()
            example = torch.zeros(1, rn.sequence_frames, 6, *rn.input_hw, dtype=torch.uint8)
        rows = layer_table(net, example)
        total = sum(r["params"] for r in rows)
        numbers[size] = {"layers": rows, "params": total}
        stem = f"{network.lower()}-architecture-{size}"
        files.append(_draw(rows, f"{network} ({size}, input {example.shape[-2]}x{example.shape[-1]}): {total:,} "
                                 "parameters", ctx.out / f"{stem}.png"))
        table = [["layer", "kernel/stride", "groups", "output", "parameters"]] + [
            [r["layer"], f"{r['kernel']}/{r['stride']}" if r["kernel"] is not None else "",
             str(r["groups"] or ""), "x".join(str(v) for v in r["shape"]), f"{r['params']:,}"]
            for r in rows if r["layer"] != "ReLU"]
        sections.append(f"**{size}** ({total:,} parameters)\n\n![{stem}]({stem}.png)\n\n{md_table(table)}")
    return Result(files, "\n\n".join(sections), PAPER_TEXT[network], DIFFERENCE[network], numbers)


PAPER_TEXT = {
    "MCN": "Two conv/max-pool blocks taking 6 -> 64 channels, a grouped convolution of cardinality 4 (kernel 3, no "
           "channel expansion), pooling and two dense layers, softmax; filter counts and input size not given.",
    "RN": "Three conv blocks, a grouped convolution, an LSTM of 60 units over 5 frames and a dense layer with two "
          "outputs; filter counts and input size not given.",
}
DIFFERENCE = {
    "MCN": "The paper fixes the structure, not the widths: `paper` is sized so that the groups 1 -> 4 savings match "
           "its table, `compact` (shipped) uses fewer channels at 64x128 for a CPU.",
    "RN": "Same as the MCN: the structure is the paper's, the widths ours (the grouped layer's 256 channels in "
          "`paper` are pinned by the paper's parameter saving).",
}


class _Item:
    """One network's architecture figure."""

    def __init__(self, network: str) -> None:
        self.NAME = f"{network.lower()}-architecture"
        self.TITLE = f"Fig. {network} Architecture"
        self.network = network

    def build(self, ctx: Context) -> Result:
        """Build the item."""
        return _build(ctx, self.network)


MCN_ITEM, RN_ITEM = _Item("MCN"), _Item("RN")
