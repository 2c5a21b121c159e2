follower: l-psi-vision-v1
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 20
params:
  in_view_threshold: 0.5320464272242218
  max_relative_range_sigma: 0.7667399593214661
  max_bearing_sigma_rad: 0.0517398573052835
  tracker:
    accel_noise_mps2: 1.6060126242205834
    gate_chi2: 11.187755478314775
    lost_after_s: 2.712201194496042
  lost_target:
    forecast_s: 2.1799119027714324
  speed_gain_rc_per_mps: 39.31585519244478
  separation_gain_per_s: 1.6873237443556377
  bearing_gain_per_s: 0.8561792765061821
  heading_speed_mps: 0.6348928641348845
  min_gap_m: 1.1087511031674342
val_score: 0.5683638360856325
default_val_score: 0.5624770977257103
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.5624770977257103
  val_episodes: 420
  val_success: 0.6428571428571429
- setting: trial 20
  params:
    in_view_threshold: 0.5320464272242218
    max_relative_range_sigma: 0.7667399593214661
    max_bearing_sigma_rad: 0.0517398573052835
    tracker:
      accel_noise_mps2: 1.6060126242205834
      gate_chi2: 11.187755478314775
      lost_after_s: 2.712201194496042
    lost_target:
      forecast_s: 2.1799119027714324
    speed_gain_rc_per_mps: 39.31585519244478
    separation_gain_per_s: 1.6873237443556377
    bearing_gain_per_s: 0.8561792765061821
    heading_speed_mps: 0.6348928641348845
    min_gap_m: 1.1087511031674342
  train_score: 0.5882842419364707
  val_score: 0.5683638360856325
  val_episodes: 420
  val_success: 0.6523809523809524
- setting: trial 1
  params:
    in_view_threshold: 0.5976311927657526
    max_relative_range_sigma: 0.8425518534432109
    max_bearing_sigma_rad: 0.05888518753760857
    tracker:
      accel_noise_mps2: 0.2596497017521011
      gate_chi2: 4.15098734953473
      lost_after_s: 2.5480735829794328
    lost_target:
      forecast_s: 2.011944852089671
    speed_gain_rc_per_mps: 35.450425188638675
    separation_gain_per_s: 2.8312255828459496
    bearing_gain_per_s: 1.7414595755201463
    heading_speed_mps: 0.4884053941402852
    min_gap_m: 1.0683175057718732
  train_score: 0.5824633634730848
  val_score: 0.43892974944214597
  val_episodes: 420
  val_success: 0.5404761904761904
- setting: trial 23
  params:
    in_view_threshold: 0.5406843101476604
    max_relative_range_sigma: 0.6111516374221012
    max_bearing_sigma_rad: 0.08312666892617064
    tracker:
      accel_noise_mps2: 2.8292978066521033
      gate_chi2: 10.230038733200054
      lost_after_s: 2.591676606277826
    lost_target:
      forecast_s: 1.95914227887738
    speed_gain_rc_per_mps: 36.71297895576407
    separation_gain_per_s: 1.231947047910994
    bearing_gain_per_s: 0.7498104637505696
    heading_speed_mps: 0.3841971639649505
    min_gap_m: 1.0877947323636443
  train_score: 0.5207166466512317
  val_score: 0.563347095337906
  val_episodes: 420
  val_success: 0.6428571428571429
