"""RC commands <-> the RN's normalised outputs, and the MCN's classes (no torch).

Both RN outputs are scaled to [-1, 1] so the additive L2 loss weighs them
alike and an RMSE in normalised units is half of it in % of the range.

Throttle labels (:data:`THROTTLE_LABELS`):

``rc`` (the paper's, ``dnn-hierarchy-v1``)
    The recorded RC throttle.
``signed-brake`` (``dnn-hierarchy-v2``)
    A recorded throttle below the ESC's dead-band (the driver braking) is
    labelled :data:`BRAKE_LABEL_RC` instead of ~0.  With squared error a
    state the network cannot tell apart from driving ones is regressed to a
    mean; with the brake label at -25 RC that mean falls below the
    dead-band once about a third of such states are braking ones (against
    a drive label of ~12 RC), not only when nearly all of them are, so the
    network brakes when braking is likely.  Its output is clipped to
    [0, 100] before it reaches the car.
"""

from __future__ import annotations

import numpy as np

from vehicle_model.actuators import STEERING_RANGE_RC, THROTTLE_RANGE_RC
from vehicle_model.errors import ConfigError
from vehicle_model.params import ActuatorParams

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


THROTTLE_LABELS = ("rc", "signed-brake")
BRAKE_LABEL_RC = -25.0


def throttle_targets(throttle_rc: np.ndarray, label: str,
                     deadband_rc: float = ActuatorParams().throttle_deadband_rc) -> np.ndarray:
    """The throttle the RN is trained on, RC units, for a label kind of :data:`THROTTLE_LABELS`."""
    if label not in THROTTLE_LABELS:
        raise ConfigError(f"throttle label must be one of {', '.join(THROTTLE_LABELS)}, got {label!r}")
    throttle_rc = np.asarray(throttle_rc, dtype=float)
    if label == "rc":
        return throttle_rc
    return np.where(throttle_rc < deadband_rc, BRAKE_LABEL_RC, throttle_rc)
