# Held-out walk: never trained on, never used to select a model or a setting; run only to report (README, model card).
name: heldout-spiral
version: 1
description: a spiral from 4 m radius inwards, then standing 5 s
duration_s: 45.0
pedestrian: A
walk:
  start: [2.50, 0.00]
  start_delay_s: 1.0
  legs:
    - {to: [2.74, -1.22], speed: 1.00}
    - {to: [3.34, -2.29], speed: 1.00}
    - {to: [4.24, -3.11], speed: 1.00}
    - {to: [5.33, -3.61], speed: 1.00}
    - {to: [6.50, -3.75], speed: 1.00}
    - {to: [7.64, -3.52], speed: 1.00}
    - {to: [8.65, -2.95], speed: 1.00}
    - {to: [9.41, -2.12], speed: 1.00}
    - {to: [9.88, -1.10], speed: 1.00}
    - {to: [10.00, -0.00], speed: 1.00}
    - {to: [9.78, 1.07], speed: 1.00}
    - {to: [9.25, 2.00], speed: 1.00}
    - {to: [8.47, 2.71], speed: 1.00}
    - {to: [7.52, 3.14], speed: 1.00}
    - {to: [6.50, 3.25], speed: 1.00}
    - {to: [5.51, 3.04], speed: 1.00}
    - {to: [4.65, 2.55], speed: 1.00}
    - {to: [3.99, 1.82], speed: 1.00}
    - {to: [3.60, 0.94], speed: 1.00}
    - {to: [3.50, 0.00], speed: 1.00}
    - {to: [3.69, -0.91], speed: 1.00}
    - {to: [4.15, -1.70], speed: 1.00}
    - {to: [4.82, -2.31], speed: 1.00}
    - {to: [5.63, -2.66], speed: 1.00}
    - {to: [6.50, -2.75], speed: 1.00}
    - {to: [7.33, -2.57], speed: 1.00}
    - {to: [8.06, -2.14], speed: 1.00}
    - {to: [8.60, -1.53], speed: 1.00}
    - {to: [8.93, -0.79], speed: 1.00}
    - {to: [9.00, -0.00], speed: 1.00}
    - {to: [8.83, 0.76], speed: 1.00}
    - {to: [8.44, 1.41], speed: 1.00}
    - {to: [7.88, 1.90], speed: 1.00}
    - {to: [7.21, 2.19], speed: 1.00}
    - {to: [6.50, 2.25], speed: 1.00}
    - {to: [5.82, 2.09], speed: 1.00}
    - {to: [5.24, 1.74], speed: 1.00}
    - {to: [4.80, 1.23], speed: 1.00}
    - {to: [4.55, 0.63], speed: 1.00}
    - {to: [4.50, 0.00], speed: 1.00}
    - {to: [4.65, -0.60], speed: 1.00}
    - {to: [4.96, -1.12], speed: 1.00}
    - {to: [5.41, -1.50], speed: 1.00}
    - {to: [5.94, -1.71], speed: 1.00}
    - {to: [6.50, -1.75], speed: 1.00}
    - {to: [7.03, -1.62], speed: 1.00}
    - {to: [7.47, -1.33], speed: 1.00}
    - {to: [7.79, -0.94], speed: 1.00}
    - {to: [7.97, -0.48], speed: 1.00}
    - {to: [8.00, -0.00], speed: 1.00}
    - {to: [7.88, 0.45], speed: 1.00}
    - {to: [7.63, 0.82], speed: 1.00}
    - {to: [7.29, 1.09], speed: 1.00}
    - {to: [6.90, 1.24], speed: 1.00}
    - {to: [6.50, 1.25], speed: 1.00}
    - {to: [6.13, 1.14], speed: 1.00}
    - {to: [5.82, 0.93], speed: 1.00}
    - {to: [5.61, 0.65], speed: 1.00}
    - {to: [5.50, 0.32], speed: 1.00}
    - {pause: 5.0}
