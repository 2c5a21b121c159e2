# Held-out walk: never trained on, never used to select a model or a setting; run only to report (README, model card).
name: heldout-figure-eight
version: 1
description: a figure eight, 7 m long, 4.4 m wide, one and a half times
duration_s: 45.0
pedestrian: A
walk:
  start: [7.00, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [7.68, 0.84], speed: 1.10}
    - {to: [8.34, 1.56], speed: 1.10}
    - {to: [8.94, 2.03], speed: 1.10}
    - {to: [9.47, 2.20], speed: 1.10}
    - {to: [9.91, 2.03], speed: 1.10}
    - {to: [10.23, 1.56], speed: 1.10}
    - {to: [10.43, 0.84], speed: 1.10}
    - {to: [10.50, 0.00], speed: 1.10}
    - {to: [10.43, -0.84], speed: 1.10}
    - {to: [10.23, -1.56], speed: 1.10}
    - {to: [9.91, -2.03], speed: 1.10}
    - {to: [9.47, -2.20], speed: 1.10}
    - {to: [8.94, -2.03], speed: 1.10}
    - {to: [8.34, -1.56], speed: 1.10}
    - {to: [7.68, -0.84], speed: 1.10}
    - {to: [7.00, -0.00], speed: 1.10}
    - {to: [6.32, 0.84], speed: 1.10}
    - {to: [5.66, 1.56], speed: 1.10}
    - {to: [5.06, 2.03], speed: 1.10}
    - {to: [4.53, 2.20], speed: 1.10}
    - {to: [4.09, 2.03], speed: 1.10}
    - {to: [3.77, 1.56], speed: 1.10}
    - {to: [3.57, 0.84], speed: 1.10}
    - {to: [3.50, 0.00], speed: 1.10}
    - {to: [3.57, -0.84], speed: 1.10}
    - {to: [3.77, -1.56], speed: 1.10}
    - {to: [4.09, -2.03], speed: 1.10}
    - {to: [4.53, -2.20], speed: 1.10}
    - {to: [5.06, -2.03], speed: 1.10}
    - {to: [5.66, -1.56], speed: 1.10}
    - {to: [6.32, -0.84], speed: 1.10}
    - {to: [7.00, -0.00], speed: 1.10}
    - {to: [7.68, 0.84], speed: 1.10}
    - {to: [8.34, 1.56], speed: 1.10}
    - {to: [8.94, 2.03], speed: 1.10}
    - {to: [9.47, 2.20], speed: 1.10}
    - {to: [9.91, 2.03], speed: 1.10}
    - {to: [10.23, 1.56], speed: 1.10}
    - {to: [10.43, 0.84], speed: 1.10}
    - {to: [10.50, 0.00], speed: 1.10}
    - {to: [10.43, -0.84], speed: 1.10}
    - {to: [10.23, -1.56], speed: 1.10}
    - {to: [9.91, -2.03], speed: 1.10}
    - {to: [9.47, -2.20], speed: 1.10}
    - {to: [8.94, -2.03], speed: 1.10}
    - {to: [8.34, -1.56], speed: 1.10}
    - {to: [7.68, -0.84], speed: 1.10}
    - {to: [7.00, -0.00], speed: 1.10}
