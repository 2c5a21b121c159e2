# DAgger's validation walk (ftl dagger selects its best round on these, seeds 100-101); never in the demo, never trained on.
name: val-exit-return
version: 1
description: walks ahead, steps 3 m aside out of view, walks on, steps back, walks on and stops
duration_s: 30.0
pedestrian: A
walk:
  start: [2.50, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [7.50, 0.00], speed: 1.20}
    - {to: [8.00, 3.20], speed: 2.00}
    - {to: [11.00, 3.20], speed: 1.20}
    - {to: [11.50, 0.00], speed: 1.50}
    - {to: [15.00, 0.00], speed: 1.20}
