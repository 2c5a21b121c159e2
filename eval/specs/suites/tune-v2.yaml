name: tune
version: 2
kind: tune
description: for tuning, training and model selection, with other people in the scene
  and ray-cast occlusion on; train and val walks are disjoint, and new walks and seeds,
  none of tune-v1's
splits:
  train:
    walks:
      families:
      - curve
      - speed-profile
      - step-back
      - lateral-exit
      - spiral
      - u-turn
      - start-offset
      - sensing
      - clutter
      - crossing
      - alongside
      - overtaking
      - standing
      - fork
      - clutter-bare
      per_family: 8
      first_seed: 3000
      occlusion: true
    seeds:
    - 10
    - 11
    digest: 417f2979818fad1f3587634acfb19ba6ffec3a1c7c764180f1adf686ff76f807
  val:
    walks:
      families:
      - curve
      - speed-profile
      - step-back
      - lateral-exit
      - spiral
      - u-turn
      - start-offset
      - sensing
      - clutter
      - crossing
      - alongside
      - overtaking
      - standing
      - fork
      - clutter-bare
      per_family: 14
      first_seed: 4000
      occlusion: true
    seeds:
    - 10
    - 11
    digest: 44efda0c47f63653c862983a3eef1465b840f94ab35ae76e238e8dec84c0b940
