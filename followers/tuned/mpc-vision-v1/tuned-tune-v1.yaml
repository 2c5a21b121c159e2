follower: mpc-vision-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 21
params:
  in_view_threshold: 0.7311337052962918
  max_relative_range_sigma: 0.10881759597337683
  max_bearing_sigma_rad: 0.20070946986247917
  tracker:
    accel_noise_mps2: 2.4599321752962933
    gate_chi2: 6.077692236937146
    lost_after_s: 0.802992269986406
  lost_target:
    forecast_s: 0.9329943835738798
  speed_gain_rc_per_mps: 14.55521357738424
  problem:
    w_position: 1.6968413497361918
    w_speed: 0.07516558950853795
    w_view: 7.616846946645594
    w_steer_rate: 0.82866135689012
    w_accel_rate: 0.05373574521143398
    min_distance_m: 0.699162590833958
    timing: iterations
val_score: 0.8914369412124746
default_val_score: 0.7678632250514268
rescored:
- setting: default
  params:
    problem:
      timing: iterations
  train_score: null
  val_score: 0.7678632250514268
  val_episodes: 54
  val_success: 0.8333333333333334
- setting: trial 15
  params:
    in_view_threshold: 0.8140335593355474
    max_relative_range_sigma: 0.18206567917168037
    max_bearing_sigma_rad: 0.15972827469337997
    tracker:
      accel_noise_mps2: 3.8553173370235365
      gate_chi2: 6.54189766052489
      lost_after_s: 0.8911712773288568
    lost_target:
      forecast_s: 0.5549411101442918
    speed_gain_rc_per_mps: 23.955062168684474
    problem:
      w_position: 1.7672434257591427
      w_speed: 0.07403153893621836
      w_view: 2.555214118967553
      w_steer_rate: 0.5050855133046416
      w_accel_rate: 0.06196593415544257
      min_distance_m: 0.6120666725108751
      timing: iterations
  train_score: 0.9715926020155676
  val_score: 0.7878372174207486
  val_episodes: 54
  val_success: 0.8888888888888888
- setting: trial 23
  params:
    in_view_threshold: 0.8829472336030881
    max_relative_range_sigma: 0.12220925991965183
    max_bearing_sigma_rad: 0.15384387166086885
    tracker:
      accel_noise_mps2: 1.8988209821819886
      gate_chi2: 5.38176258373815
      lost_after_s: 1.1665936030300939
    lost_target:
      forecast_s: 0.7712292361225435
    speed_gain_rc_per_mps: 15.316961929992804
    problem:
      w_position: 0.9846672126219848
      w_speed: 0.08561259661994236
      w_view: 3.273090877592028
      w_steer_rate: 0.774900689320636
      w_accel_rate: 0.07972204341447726
      min_distance_m: 0.6225015659823542
      timing: iterations
  train_score: 0.9689472508467831
  val_score: 0.8346770656968088
  val_episodes: 54
  val_success: 0.9074074074074074
- setting: trial 21
  params:
    in_view_threshold: 0.7311337052962918
    max_relative_range_sigma: 0.10881759597337683
    max_bearing_sigma_rad: 0.20070946986247917
    tracker:
      accel_noise_mps2: 2.4599321752962933
      gate_chi2: 6.077692236937146
      lost_after_s: 0.802992269986406
    lost_target:
      forecast_s: 0.9329943835738798
    speed_gain_rc_per_mps: 14.55521357738424
    problem:
      w_position: 1.6968413497361918
      w_speed: 0.07516558950853795
      w_view: 7.616846946645594
      w_steer_rate: 0.82866135689012
      w_accel_rate: 0.05373574521143398
      min_distance_m: 0.699162590833958
      timing: iterations
  train_score: 0.9686209436693254
  val_score: 0.8914369412124746
  val_episodes: 54
  val_success: 0.9444444444444444
