"""Physical parameters of the 1/6-scale follower vehicle.

The paper's car is a 1/6-scale RC platform (an X-Maxx class chassis with a
NUC, a ZED stereo camera and a LiFePO4 pack).  The paper gives none of its
physical constants, so every value below is **assumed**: chosen to be
plausible for such a car, not measured.  The ones a user is most likely to
want to change for a real vehicle are the wheelbase, the steering limit and
the top speed.
"""

from __future__ import annotations

from dataclasses import dataclass

from vehicle_model.errors import ConfigError
from vehicle_model.validation import (
    require_choice,
    require_non_negative,
    require_positive,
)

GRAVITY_MPS2 = 9.81
MODELS = ("kinematic", "single_track")


@dataclass(frozen=True)
class VehicleParams:
    """Chassis, tyres and the choice of dynamics model (all values assumed).

    Attributes
    ----------
    model
        ``"kinematic"`` (kinematic bicycle at the centre of mass) or
        ``"single_track"`` (dynamic single-track with linear tyres, blended
        into the kinematic model at low speed).
    wheelbase_m
        Distance between the axles, m.
    cog_to_front_m
        Centre of mass to front axle, m (the rear distance is derived).
    length_m, width_m
        Body footprint used for collisions, m.
    mass_kg
        Total mass, kg.
    yaw_inertia_kgm2
        Moment of inertia about the vertical axis, kg m^2.
    cog_height_m
        Height of the centre of mass, m (longitudinal load transfer).
    cornering_stiffness_front_per_rad, cornering_stiffness_rear_per_rad
        Load-normalised linear cornering stiffness C_S, 1/rad (lateral force
        per unit normal load per radian of slip).
    friction_mu
        Tyre-road friction coefficient, dimensionless.
    blend_low_mps, blend_high_mps
        Below ``blend_low_mps`` the single-track model is exactly kinematic;
        above ``blend_high_mps`` it is fully dynamic; in between the two are
        blended smoothly, m/s.
    kinematic_relaxation_s
        Time constant with which the single-track model's yaw rate and slip
        angle relax to their kinematic values at low speed, s.
    """

    model: str = "kinematic"
    wheelbase_m: float = 0.50
    cog_to_front_m: float = 0.25
    length_m: float = 0.75
    width_m: float = 0.45
    mass_kg: float = 12.0
    yaw_inertia_kgm2: float = 0.60
    cog_height_m: float = 0.12
    cornering_stiffness_front_per_rad: float = 4.0
    cornering_stiffness_rear_per_rad: float = 4.5
    friction_mu: float = 0.9
    blend_low_mps: float = 0.3
    blend_high_mps: float = 0.8
    kinematic_relaxation_s: float = 0.02

    def __post_init__(self) -> None:
        require_choice(self, "model", MODELS)
        require_positive(
            self, "wheelbase_m", "cog_to_front_m", "length_m", "width_m", "mass_kg",
            "yaw_inertia_kgm2", "cornering_stiffness_front_per_rad",
            "cornering_stiffness_rear_per_rad", "friction_mu", "blend_low_mps",
            "blend_high_mps", "kinematic_relaxation_s",
        )
        require_non_negative(self, "cog_height_m")
        if self.cog_to_front_m >= self.wheelbase_m:
            raise ConfigError(
                f"VehicleParams.cog_to_front_m must be < wheelbase_m "
                f"({self.wheelbase_m}), got {self.cog_to_front_m!r}"
            )
        if self.blend_high_mps <= self.blend_low_mps:
            raise ConfigError(
                f"VehicleParams.blend_high_mps must be > blend_low_mps "
                f"({self.blend_low_mps}), got {self.blend_high_mps!r}"
            )

    @property
    def cog_to_rear_m(self) -> float:
        """Centre of mass to rear axle, m."""
        return self.wheelbase_m - self.cog_to_front_m


@dataclass(frozen=True)
class ActuatorParams:
    """Steering servo and motor ESC of the RC car (all values assumed).

    Attributes
    ----------
    max_steer_rad
        Front-wheel angle at RC steering +-100, rad.
    servo_time_constant_s
        First-order lag of the steering servo, s.
    servo_rate_radps
        Slew-rate limit of the steering servo, rad/s.
    max_drive_accel_mps2
        Acceleration from rest at RC throttle 100, m/s^2.
    drag_linear_per_s, drag_quadratic_per_m
        Resistance ``c1 v + c2 v^2`` as a deceleration, 1/s and 1/m.  With the
        defaults the top speed at full throttle is 3.0 m/s.
    esc_time_constant_s
        First-order lag between the throttle command and the motor, s.
    throttle_deadband_rc
        RC throttle below which the ESC brakes instead of driving.
    brake_decel_mps2
        Deceleration of the ESC's brake at (near) zero throttle, m/s^2.
    emergency_brake_decel_mps2
        Deceleration when a command asks for an emergency stop, m/s^2.
    brake_speed_scale_mps
        Speed below which braking fades out smoothly so that the car comes to
        rest without reversing, m/s.
    """

    max_steer_rad: float = 0.50
    servo_time_constant_s: float = 0.08
    servo_rate_radps: float = 5.0
    max_drive_accel_mps2: float = 3.0
    drag_linear_per_s: float = 0.4
    drag_quadratic_per_m: float = 0.2
    esc_time_constant_s: float = 0.10
    throttle_deadband_rc: float = 2.0
    brake_decel_mps2: float = 2.5
    emergency_brake_decel_mps2: float = 5.0
    brake_speed_scale_mps: float = 0.05

    def __post_init__(self) -> None:
        require_positive(
            self, "max_steer_rad", "servo_time_constant_s", "servo_rate_radps",
            "max_drive_accel_mps2", "esc_time_constant_s", "brake_decel_mps2",
            "emergency_brake_decel_mps2", "brake_speed_scale_mps",
        )
        require_non_negative(
            self, "drag_linear_per_s", "drag_quadratic_per_m", "throttle_deadband_rc"
        )
        if self.drag_linear_per_s == 0 and self.drag_quadratic_per_m == 0:
            raise ConfigError("ActuatorParams needs some drag: drag_linear_per_s and "
                              "drag_quadratic_per_m are both 0, so the top speed is unbounded")

    @property
    def top_speed_mps(self) -> float:
        """Steady speed at full throttle, m/s."""
        return steady_speed(1.0, self)


def steady_speed(drive_fraction: float, params: ActuatorParams) -> float:
    """Speed at which drive and drag balance for a throttle fraction in [0, 1], m/s."""
    a = params.max_drive_accel_mps2 * drive_fraction
    c1, c2 = params.drag_linear_per_s, params.drag_quadratic_per_m
    if c2 == 0:
        return a / c1
    return (-c1 + (c1 * c1 + 4.0 * c2 * a) ** 0.5) / (2.0 * c2)
