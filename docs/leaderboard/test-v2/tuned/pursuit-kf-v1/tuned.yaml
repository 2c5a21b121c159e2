follower: pursuit-kf-v1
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
  tracker:
    accel_noise_mps2: 1.7553133829856002
    gate_chi2: 11.619627302474232
    lost_after_s: 0.5639988892658077
  lost_target:
    forecast_s: 0.42823928492992847
  speed_gain_rc_per_mps: 31.36828130185591
  lookahead_min_m: 0.791334141587898
  lookahead_gain_s: 0.775918568176371
  integral_weight: 0.33017584753140317
  gap_weight: 22.8153670021275
  rate_weight: 0.4929603299601067
  accel_weight: 0.24952930409366733
val_score: 0.6506358003340719
default_val_score: 0.6307644047549416
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.6307644047549416
  val_episodes: 420
  val_success: 0.6857142857142857
- setting: trial 20
  params:
    tracker:
      accel_noise_mps2: 1.7553133829856002
      gate_chi2: 11.619627302474232
      lost_after_s: 0.5639988892658077
    lost_target:
      forecast_s: 0.42823928492992847
    speed_gain_rc_per_mps: 31.36828130185591
    lookahead_min_m: 0.791334141587898
    lookahead_gain_s: 0.775918568176371
    integral_weight: 0.33017584753140317
    gap_weight: 22.8153670021275
    rate_weight: 0.4929603299601067
    accel_weight: 0.24952930409366733
  train_score: 0.5934770609933591
  val_score: 0.6506358003340719
  val_episodes: 420
  val_success: 0.7071428571428572
- setting: trial 14
  params:
    tracker:
      accel_noise_mps2: 1.7856040018090977
      gate_chi2: 22.821497166189612
      lost_after_s: 0.5252003924955471
    lost_target:
      forecast_s: 0.4573362250569596
    speed_gain_rc_per_mps: 23.449054003380013
    lookahead_min_m: 1.2721468959829698
    lookahead_gain_s: 0.768551457960418
    integral_weight: 0.28654693196176195
    gap_weight: 28.14264076873541
    rate_weight: 0.317798441904732
    accel_weight: 0.32761660043583596
  train_score: 0.5934733744718226
  val_score: 0.6464113727845433
  val_episodes: 420
  val_success: 0.7
- setting: trial 4
  params:
    tracker:
      accel_noise_mps2: 1.4740543358708968
      gate_chi2: 13.671219953393765
      lost_after_s: 0.8680329148993704
    lost_target:
      forecast_s: 0.5836378548406773
    speed_gain_rc_per_mps: 16.039992282346436
    lookahead_min_m: 1.2274215418852452
    lookahead_gain_s: 0.8982754785850314
    integral_weight: 0.43860151346232035
    gap_weight: 28.836862312182287
    rate_weight: 0.42906503821379666
    accel_weight: 0.3917663856321237
  train_score: 0.5932218968811119
  val_score: 0.6281442475287293
  val_episodes: 420
  val_success: 0.6833333333333333
