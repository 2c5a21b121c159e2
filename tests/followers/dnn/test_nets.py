"""Shapes, the groups switch, streaming vs. whole-sequence RN, and the parameter/FLOP counts."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch

from followers.dnn.config import McnConfig, RnConfig, preset
from followers.dnn.nets import ClassifierNet, RegressionNet
from followers.dnn.summary import count_mcn, count_rn, lstm_flops, summary_rows, trainable_parameters
from vehicle_model.errors import ConfigError


@pytest.mark.parametrize("size", ["compact", "paper"])
def test_output_shapes_and_dtypes(size):
    mcn_cfg, rn_cfg = preset(size)
    h, w = mcn_cfg.input_hw
    frames = torch.randint(0, 256, (3, 6, h, w), dtype=torch.uint8)
    logits = ClassifierNet(mcn_cfg)(frames)
    assert logits.shape == (3, 2) and logits.dtype == torch.float32
    probs = ClassifierNet(mcn_cfg).probabilities(frames)
    assert torch.allclose(probs.sum(-1), torch.ones(3))
    seq = torch.randint(0, 256, (2, 5, 6, *rn_cfg.input_hw), dtype=torch.uint8)
    out = RegressionNet(rn_cfg)(seq)
    assert out.shape == (2, 2) and out.dtype == torch.float32


def test_more_than_two_classes():
    net = ClassifierNet(McnConfig(classes=3))
    assert net(torch.zeros(1, 6, 64, 128, dtype=torch.uint8)).shape == (1, 3)


@pytest.mark.parametrize("make, channels", [(lambda g: ClassifierNet(McnConfig(groups=g)), 64),
                                            (lambda g: RegressionNet(RnConfig(groups=g)), 64),
                                            (lambda g: RegressionNet(dataclasses.replace(
                                                preset("paper")[1], groups=g)), 256)])
def test_groups_switch_removes_three_quarters_of_the_grouped_kernel(make, channels):
    # A C -> C, 3x3 convolution holds C*C*9 weights; with 4 groups each output sees C/4 inputs.
    expected = channels * channels * 9 - channels * (channels // 4) * 9
    assert trainable_parameters(make(1)) - trainable_parameters(make(4)) == expected


def test_no_batch_norm_anywhere():
    for net in (ClassifierNet(), RegressionNet(), *(cls(cfg) for cls, cfg in zip(
            (ClassifierNet, RegressionNet), preset("paper")))):
        assert not any(isinstance(m, torch.nn.modules.batchnorm._BatchNorm) for m in net.modules())


def test_streaming_rn_equals_the_whole_sequence():
    torch.manual_seed(0)
    net = RegressionNet().eval()
    seq = torch.randint(0, 256, (1, 5, 6, 64, 128), dtype=torch.uint8)
    with torch.no_grad():
        whole = net(seq)
        h, c = net.zero_state()
        for t in range(5):
            out, h, c = net.lstm_step(net.frame_features(seq[:, t]), h, c)
    assert torch.allclose(whole, out, atol=1e-6)


def test_flop_count_of_a_small_mcn_matches_the_hand_formula():
    cfg = McnConfig(input_hw=(32, 32), conv1_channels=8, conv1_stride=1, dense_units=16, groups=4)
    # conv1 at 32x32, conv2 at 16x16, grouped conv at 8x8, pool to 4x4, two dense layers; 2 FLOPs per MAC.
    macs = (32 * 32 * 8 * 6 * 9) + (16 * 16 * 64 * 8 * 9) + (8 * 8 * 64 * 16 * 9) + (64 * 16 * 16) + (16 * 2)
    assert count_mcn(cfg).flops == 2 * macs


def test_rn_flops_include_the_lstm():
    cfg = RnConfig()
    without = count_rn(cfg).flops - lstm_flops(cfg.feature_size, 60, 5)
    assert lstm_flops(512, 60, 5) == 2 * 5 * 4 * 60 * (512 + 60)
    assert without > 0 and count_rn(cfg).flops > without


def test_paper_size_reproduces_the_papers_reductions():
    rows = {r["network"]: r for r in summary_rows("paper")}
    for name in ("MCN", "RN"):
        assert abs(rows[name]["params_pct"] - rows[name]["paper_params_pct"]) < 0.25
        assert abs(rows[name]["flops_pct"] - rows[name]["paper_flops_pct"]) < 0.25
    assert rows["RN"]["params_standard"] == pytest.approx(2.23e6, rel=0.02)
    assert rows["MCN"]["params_standard"] == pytest.approx(520e3, rel=0.02)


def test_bad_groups_are_refused():
    with pytest.raises(ConfigError, match="groups"):
        McnConfig(groups=3)
    with pytest.raises(ConfigError, match="unknown network size"):
        preset("huge")


def test_frames_outside_uint8_scaling_are_scaled_inside():
    net = ClassifierNet().eval()
    frames = np.random.default_rng(0).integers(0, 256, (1, 6, 64, 128), dtype=np.uint8)
    a = net(torch.from_numpy(frames))
    b = net(torch.from_numpy(frames).float())
    assert torch.allclose(a, b)
