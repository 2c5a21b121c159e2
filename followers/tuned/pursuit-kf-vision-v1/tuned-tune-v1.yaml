follower: pursuit-kf-vision-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 10
params:
  in_view_threshold: 0.42034273631799257
  max_relative_range_sigma: 0.38939134980335477
  max_bearing_sigma_rad: 0.08063143853407015
  tracker:
    accel_noise_mps2: 2.4729799674924395
    gate_chi2: 8.564757573334203
    lost_after_s: 1.3966760854545541
  lost_target:
    forecast_s: 0.6790361992586859
  speed_gain_rc_per_mps: 8.060388407770837
  lookahead_min_m: 1.9452251047637712
  lookahead_gain_s: 0.7492593701242919
  integral_weight: 0.7196032518214976
  gap_weight: 28.849462417916403
  rate_weight: 3.1119294378681066
  accel_weight: 0.9960698287145431
val_score: 0.800318919691582
default_val_score: 0.7330593590416525
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.7330593590416525
  val_episodes: 54
  val_success: 0.7777777777777778
- setting: trial 21
  params:
    in_view_threshold: 0.2173839756046832
    max_relative_range_sigma: 0.32683006828473443
    max_bearing_sigma_rad: 0.07770486705880132
    tracker:
      accel_noise_mps2: 3.761805368116801
      gate_chi2: 14.423810163339972
      lost_after_s: 0.5715753342301556
    lost_target:
      forecast_s: 0.5486082250395445
    speed_gain_rc_per_mps: 24.52462650473501
    lookahead_min_m: 2.362565184854947
    lookahead_gain_s: 0.875443292342389
    integral_weight: 0.8450887174014227
    gap_weight: 14.04954425723324
    rate_weight: 9.761444347041206
    accel_weight: 0.8036595458581752
  train_score: 0.9744201203704279
  val_score: 0.7845490998888225
  val_episodes: 54
  val_success: 0.8518518518518519
- setting: trial 15
  params:
    in_view_threshold: 0.293466706871924
    max_relative_range_sigma: 0.22937998509080143
    max_bearing_sigma_rad: 0.09129271168625956
    tracker:
      accel_noise_mps2: 3.6733937197986255
      gate_chi2: 13.05393160139183
      lost_after_s: 1.4965309251928935
    lost_target:
      forecast_s: 0.45685280063953976
    speed_gain_rc_per_mps: 15.983456432096528
    lookahead_min_m: 2.3971027342209643
    lookahead_gain_s: 0.787300539074314
    integral_weight: 0.8155894314700876
    gap_weight: 12.899504733399228
    rate_weight: 7.9504933023753015
    accel_weight: 0.9654318561364367
  train_score: 0.9744155033897223
  val_score: 0.7945251293171613
  val_episodes: 54
  val_success: 0.8518518518518519
- setting: trial 10
  params:
    in_view_threshold: 0.42034273631799257
    max_relative_range_sigma: 0.38939134980335477
    max_bearing_sigma_rad: 0.08063143853407015
    tracker:
      accel_noise_mps2: 2.4729799674924395
      gate_chi2: 8.564757573334203
      lost_after_s: 1.3966760854545541
    lost_target:
      forecast_s: 0.6790361992586859
    speed_gain_rc_per_mps: 8.060388407770837
    lookahead_min_m: 1.9452251047637712
    lookahead_gain_s: 0.7492593701242919
    integral_weight: 0.7196032518214976
    gap_weight: 28.849462417916403
    rate_weight: 3.1119294378681066
    accel_weight: 0.9960698287145431
  train_score: 0.9743036917032064
  val_score: 0.800318919691582
  val_episodes: 54
  val_success: 0.8333333333333334
