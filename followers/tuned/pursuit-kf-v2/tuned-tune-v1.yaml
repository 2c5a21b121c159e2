follower: pursuit-kf-v2
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: default
params: {}
val_score: 0.8107573518786984
default_val_score: 0.8107573518786984
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.8107573518786984
  val_episodes: 54
  val_success: 0.8518518518518519
- setting: trial 15
  params:
    people:
      appearance_weight: 1.9985818615918696
      descriptor_gate: 0.44469059726194854
      reid_distance: 0.10101936015161825
      delete_after_s: 2.904287060863186
    crowd:
      hidden_keep_s: 6.6033920342550125
      yield_margin_m: 0.6384863016664475
    tracker:
      accel_noise_mps2: 3.772893383429842
      gate_chi2: 5.613811954754942
      lost_after_s: 1.9985796975117156
    lost_target:
      forecast_s: 0.6840438156871167
    speed_gain_rc_per_mps: 29.65169671762822
    lookahead_min_m: 1.1815213330018575
    lookahead_gain_s: 0.6989519547631052
    integral_weight: 0.2679746998457662
    gap_weight: 25.012127029225624
    rate_weight: 1.429659345810279
    accel_weight: 1.6006135850245817
  train_score: 0.970782192673596
  val_score: 0.8026011861361625
  val_episodes: 54
  val_success: 0.8333333333333334
- setting: trial 22
  params:
    people:
      appearance_weight: 1.36321675405941
      descriptor_gate: 0.4454254697424842
      reid_distance: 0.09894177417653285
      delete_after_s: 2.3325143684985794
    crowd:
      hidden_keep_s: 8.016596554218992
      yield_margin_m: 0.4326607084342455
    tracker:
      accel_noise_mps2: 3.0686682450799765
      gate_chi2: 5.555890498668171
      lost_after_s: 2.1049899557801437
    lost_target:
      forecast_s: 0.4102495457943367
    speed_gain_rc_per_mps: 38.42784542372744
    lookahead_min_m: 1.223438748990699
    lookahead_gain_s: 0.6485428864171461
    integral_weight: 0.306358331158074
    gap_weight: 24.936323798526583
    rate_weight: 0.7939251567539449
    accel_weight: 0.9845672106205609
  train_score: 0.9706948054567024
  val_score: 0.795605180977099
  val_episodes: 54
  val_success: 0.8333333333333334
- setting: trial 14
  params:
    people:
      appearance_weight: 2.331758444774069
      descriptor_gate: 0.27645039318632525
      reid_distance: 0.09488586119978815
      delete_after_s: 2.9560951380575564
    crowd:
      hidden_keep_s: 7.2715644676678535
      yield_margin_m: 0.4211454318990706
    tracker:
      accel_noise_mps2: 2.372365593416298
      gate_chi2: 4.878342702126739
      lost_after_s: 2.327139761707849
    lost_target:
      forecast_s: 0.3662963882088318
    speed_gain_rc_per_mps: 37.933292452496914
    lookahead_min_m: 1.8107157745681237
    lookahead_gain_s: 0.5711825116544839
    integral_weight: 0.15214097961613904
    gap_weight: 17.568334067485097
    rate_weight: 1.8825072287626496
    accel_weight: 1.8044977169275898
  train_score: 0.9689936412218165
  val_score: 0.7902230507639295
  val_episodes: 54
  val_success: 0.8333333333333334
