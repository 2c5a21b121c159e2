# Calibration of one car for `ftl onboard --calibration examples/car-calibration.yaml`.
# Every key is a field of onboard.calibration.Calibration; an unknown key or a pulse width
# outside 900-2100 us is refused by name. Measure on the car: the servo pulse that points the
# wheels straight, the pulses of full left and full right lock, the ESC's neutral and full throttle.
steering_center_us: 1500     # RC steering 0
steering_left_us: 2000       # RC steering +100 (full left)
steering_right_us: 1000      # RC steering -100 (full right)
throttle_neutral_us: 1500    # RC throttle 0: the ESC brakes at neutral
throttle_full_us: 2000       # RC throttle 100
throttle_brake_us: 1000      # emergency stop: the ESC's hardest brake (must match the firmware's)
arming_s: 1.0                # neutral held after the board is ready, so the ESC arms
steering_slew_rc_per_s: 1000 # the servo's own rate (5 rad/s over 0.5 rad of travel)
throttle_rise_rc_per_s: 300
throttle_fall_rc_per_s: 600
encoder_m_per_edge: 0.02     # wheel circumference / encoder edges per turn, m (null: no encoder fitted)
