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
    digest: 77893eb976866d9312b2018b63f3fbc0079441b856c408a4122e716402d3fbdf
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
    digest: 02cf5ee3aef2097aa07b8b1e3ef57f6648e5b46474730977f8ff570bda097c41
