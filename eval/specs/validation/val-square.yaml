# DAgger's validation walk (ftl dagger selects its best round on these, seeds 100-101); never in the demo, never trained on.
name: val-square
version: 1
description: a 5 m square clockwise, standing 1.5 s at each corner
duration_s: 40.0
pedestrian: B
walk:
  start: [3.00, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [8.00, 0.00], speed: 1.10}
    - {pause: 1.5}
    - {to: [8.00, -5.00], speed: 1.10}
    - {pause: 1.5}
    - {to: [3.00, -5.00], speed: 1.10}
    - {pause: 1.5}
    - {to: [3.00, 0.00], speed: 1.10}
    - {pause: 1.5}
    - {to: [8.00, 0.00], speed: 1.10}
    - {pause: 1.5}
    - {to: [8.00, -5.00], speed: 1.10}
    - {pause: 1.5}
