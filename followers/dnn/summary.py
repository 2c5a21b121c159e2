"""Trainable parameters and inference FLOPs of both networks, groups 1 vs 4, beside the paper's table.

FLOPs are counted as TensorFlow's profiler counts them: inference, batch 1,
two FLOPs per multiply-accumulate.  PyTorch's ``FlopCounterMode`` counts the
convolutions and dense layers; it does not see inside ``nn.LSTM``, whose
gate products are added analytically (:func:`lstm_flops`).  One RN inference
is one 5-frame sequence; one MCN inference is one frame.
"""

from __future__ import annotations

from dataclasses import dataclass

from followers.dnn.config import McnConfig, RnConfig, preset
from followers.dnn.nets import ClassifierNet, RegressionNet
from vehicle_model.extras import optional_imports

with optional_imports(__name__):
    import torch
    from torch.utils.flop_counter import FlopCounterMode

#: The paper's counts, standard (groups 1) -> grouped (groups 4).
PAPER = {
    "MCN": {"params": (520e3, 493e3), "flops": (200e6, 186e6), "params_pct": -5.31, "flops_pct": -7.06},
    "RN": {"params": (2.23e6, 1.79e6), "flops": (3.95e9, 3.66e9), "params_pct": -19.84, "flops_pct": -7.36},
}
#: The paper's table in words (its MCN "5.20K -> 4.93K" is 520K -> 493K).
PAPER_NOTE = ("paper: RN 2.23M -> 1.79M parameters, 3.95B -> 3.66B FLOPs; MCN 520K -> 493K (printed as "
              "5.20K -> 4.93K), 200M -> 186M FLOPs")


@dataclass(frozen=True)
class NetCount:
    """Size of one network.

    Attributes
    ----------
    params
        Trainable parameters.
    flops
        FLOPs of one inference at batch 1 (2 per multiply-accumulate).
    """

    params: int
    flops: int


def trainable_parameters(net: torch.nn.Module) -> int:
    """Number of trainable parameters of ``net``."""
    return sum(p.numel() for p in net.parameters() if p.requires_grad)


def lstm_flops(input_size: int, hidden: int, steps: int) -> int:
    """FLOPs of an LSTM over ``steps`` steps: four gates of ``(input + hidden) x hidden`` products, x2."""
    return 2 * steps * 4 * hidden * (input_size + hidden)


def _counted_flops(net: torch.nn.Module, example: torch.Tensor) -> int:
    with torch.no_grad(), FlopCounterMode(display=False) as counter:
        net(example)
    return int(counter.get_total_flops())


def count_mcn(config: McnConfig) -> NetCount:
    """Parameters and FLOPs of the MCN for one frame."""
    net = ClassifierNet(config).eval()
    return NetCount(trainable_parameters(net),
                    _counted_flops(net, torch.zeros(1, 6, *config.input_hw, dtype=torch.uint8)))


def count_rn(config: RnConfig) -> NetCount:
    """Parameters and FLOPs of the RN for one sequence of ``config.sequence_frames`` frames."""
    net = RegressionNet(config).eval()
    example = torch.zeros(1, config.sequence_frames, 6, *config.input_hw, dtype=torch.uint8)
    flops = _counted_flops(net, example) + lstm_flops(config.feature_size, config.lstm_hidden,
                                                       config.sequence_frames)
    return NetCount(trainable_parameters(net), flops)


def summary_rows(size: str, input_hw: tuple[int, int] | None = None) -> list[dict]:
    """One row per network: counts at groups 1 and 4, the reductions in percent and the paper's.

    Parameters
    ----------
    size
        ``"compact"`` or ``"paper"``.
    input_hw
        Replaces the preset's input resolution, px.
    """
    standard_mcn, standard_rn = preset(size, groups=1, input_hw=input_hw)
    grouped_mcn, grouped_rn = preset(size, groups=4, input_hw=input_hw)
    rows = []
    for name, std, grp, config in (("MCN", count_mcn(standard_mcn), count_mcn(grouped_mcn), grouped_mcn),
                                   ("RN", count_rn(standard_rn), count_rn(grouped_rn), grouped_rn)):
        rows.append({
            "network": name, "size": size, "input_hw": config.input_hw,
            "params_standard": std.params, "params_grouped": grp.params,
            "params_pct": 100.0 * (grp.params / std.params - 1.0),
            "flops_standard": std.flops, "flops_grouped": grp.flops,
            "flops_pct": 100.0 * (grp.flops / std.flops - 1.0),
            "paper_params_pct": PAPER[name]["params_pct"], "paper_flops_pct": PAPER[name]["flops_pct"],
            "paper_params": PAPER[name]["params"], "paper_flops": PAPER[name]["flops"],
        })
    return rows
