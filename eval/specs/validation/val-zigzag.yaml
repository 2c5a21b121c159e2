# DAgger's validation walk (ftl dagger selects its best round on these, seeds 100-101); never in the demo, never trained on.
name: val-zigzag
version: 1
description: zigzag 3 m ahead and 2.4 m across per leg, a pause every second corner
duration_s: 40.0
pedestrian: A
walk:
  start: [2.50, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [5.50, 1.20], speed: 1.20}
    - {to: [8.50, -1.20], speed: 1.20}
    - {pause: 2.0}
    - {to: [11.50, 1.20], speed: 1.20}
    - {to: [14.50, -1.20], speed: 1.20}
    - {pause: 2.0}
    - {to: [17.50, 1.20], speed: 1.20}
    - {to: [20.50, -1.20], speed: 1.20}
    - {pause: 2.0}
    - {to: [23.50, 1.20], speed: 1.20}
    - {to: [26.50, -1.20], speed: 1.20}
    - {pause: 2.0}
    - {to: [29.50, 1.20], speed: 1.20}
    - {to: [32.50, -1.20], speed: 1.20}
    - {pause: 2.0}
