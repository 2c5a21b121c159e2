# DAgger's validation walk (ftl dagger selects its best round on these, seeds 100-101); never in the demo, never trained on.
name: val-ellipse
version: 1
description: two counter-clockwise laps of a 7 x 4.4 m ellipse
duration_s: 40.0
pedestrian: B
walk:
  start: [2.50, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [2.62, -0.57], speed: 1.10}
    - {to: [2.97, -1.10], speed: 1.10}
    - {to: [3.53, -1.56], speed: 1.10}
    - {to: [4.25, -1.91], speed: 1.10}
    - {to: [5.09, -2.13], speed: 1.10}
    - {to: [6.00, -2.20], speed: 1.10}
    - {to: [6.91, -2.13], speed: 1.10}
    - {to: [7.75, -1.91], speed: 1.10}
    - {to: [8.47, -1.56], speed: 1.10}
    - {to: [9.03, -1.10], speed: 1.10}
    - {to: [9.38, -0.57], speed: 1.10}
    - {to: [9.50, -0.00], speed: 1.10}
    - {to: [9.38, 0.57], speed: 1.10}
    - {to: [9.03, 1.10], speed: 1.10}
    - {to: [8.47, 1.56], speed: 1.10}
    - {to: [7.75, 1.91], speed: 1.10}
    - {to: [6.91, 2.13], speed: 1.10}
    - {to: [6.00, 2.20], speed: 1.10}
    - {to: [5.09, 2.13], speed: 1.10}
    - {to: [4.25, 1.91], speed: 1.10}
    - {to: [3.53, 1.56], speed: 1.10}
    - {to: [2.97, 1.10], speed: 1.10}
    - {to: [2.62, 0.57], speed: 1.10}
    - {to: [2.50, 0.00], speed: 1.10}
    - {to: [2.62, -0.57], speed: 1.10}
    - {to: [2.97, -1.10], speed: 1.10}
    - {to: [3.53, -1.56], speed: 1.10}
    - {to: [4.25, -1.91], speed: 1.10}
    - {to: [5.09, -2.13], speed: 1.10}
    - {to: [6.00, -2.20], speed: 1.10}
    - {to: [6.91, -2.13], speed: 1.10}
    - {to: [7.75, -1.91], speed: 1.10}
    - {to: [8.47, -1.56], speed: 1.10}
    - {to: [9.03, -1.10], speed: 1.10}
    - {to: [9.38, -0.57], speed: 1.10}
    - {to: [9.50, -0.00], speed: 1.10}
    - {to: [9.38, 0.57], speed: 1.10}
    - {to: [9.03, 1.10], speed: 1.10}
    - {to: [8.47, 1.56], speed: 1.10}
    - {to: [7.75, 1.91], speed: 1.10}
    - {to: [6.91, 2.13], speed: 1.10}
    - {to: [6.00, 2.20], speed: 1.10}
    - {to: [5.09, 2.13], speed: 1.10}
    - {to: [4.25, 1.91], speed: 1.10}
    - {to: [3.53, 1.56], speed: 1.10}
    - {to: [2.97, 1.10], speed: 1.10}
    - {to: [2.62, 0.57], speed: 1.10}
    - {to: [2.50, 0.00], speed: 1.10}
