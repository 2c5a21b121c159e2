name: tune
version: 1
kind: tune
description: for tuning, training and model selection; train and val walks are disjoint
splits:
  train:
    walks:
      per_family: 6
      first_seed: 1000
    seeds:
    - 0
    - 1
    digest: bb0eddefda980d7eb84fc514a5f9aaabc2ab5972d27910e315b17672cb8af915
  val:
    walks:
      per_family: 3
      first_seed: 2000
    seeds:
    - 0
    - 1
    digest: b6aec8b0cd31c913e90e327ffe71e2a20534587701c5b0a71f39c9b3e4018580
