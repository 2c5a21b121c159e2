"""RC commands <-> the RN's normalised outputs, and the MCN's classes (no torch).

Both RN outputs are scaled to [-1, 1] so the additive L2 loss weighs them
alike and an RMSE in normalised units is half of it in % of the range.
"""

from __future__ import annotations

import numpy as np

from vehicle_model.actuators import STEERING_RANGE_RC, THROTTLE_RANGE_RC

#: MCN class indices: 0 = no pedestrian in view, 1 = pedestrian in view.
NOT_IN_VIEW, IN_VIEW = 0, 1


def _half_span(bounds: tuple[float, float]) -> tuple[float, float]:
    low, high = bounds
    return (high + low) / 2.0, (high - low) / 2.0


def normalise(steering_rc: np.ndarray, throttle_rc: np.ndarray) -> np.ndarray:
    """RC steering and throttle -> ``(..., 2)`` in [-1, 1]."""
    (sc, sh), (tc, th) = _half_span(STEERING_RANGE_RC), _half_span(THROTTLE_RANGE_RC)
    return np.stack([(np.asarray(steering_rc) - sc) / sh, (np.asarray(throttle_rc) - tc) / th], axis=-1)


def denormalise(outputs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(..., 2)`` normalised outputs -> RC steering and throttle."""
    (sc, sh), (tc, th) = _half_span(STEERING_RANGE_RC), _half_span(THROTTLE_RANGE_RC)
    outputs = np.asarray(outputs)
    return outputs[..., 0] * sh + sc, outputs[..., 1] * th + tc
