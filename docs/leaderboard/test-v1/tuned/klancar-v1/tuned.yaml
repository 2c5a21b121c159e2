follower: klancar-v1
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
  tracker:
    accel_noise_mps2: 0.2691406728830082
    gate_chi2: 9.608190970946024
    lost_after_s: 2.2016958893132026
  lost_target:
    forecast_s: 0.8587103215925191
  speed_gain_rc_per_mps: 25.4713848057957
  k_x: 1.1319223331719885
  k_y: 0.5149868481006019
  k_theta: 1.1562133197330124
  window_s: 1.4102821304634034
  min_gap_m: 0.9561107260833057
val_score: 0.7856310869258322
default_val_score: 0.4920958276670848
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.4920958276670848
  val_episodes: 54
  val_success: 0.7222222222222222
- setting: trial 19
  params:
    tracker:
      accel_noise_mps2: 0.41056286038938816
      gate_chi2: 9.661818149305525
      lost_after_s: 2.4950169202426897
    lost_target:
      forecast_s: 0.6940090659922388
    speed_gain_rc_per_mps: 39.469472340994066
    k_x: 0.983167636752746
    k_y: 0.8527071325614948
    k_theta: 4.3559208323402645
    window_s: 1.1049648132696424
    min_gap_m: 0.8727584214233501
  train_score: 0.8259223110078139
  val_score: 0.7810532373866856
  val_episodes: 54
  val_success: 0.8333333333333334
- setting: trial 11
  params:
    tracker:
      accel_noise_mps2: 0.2914765887374742
      gate_chi2: 8.616820356825711
      lost_after_s: 2.4541319029740913
    lost_target:
      forecast_s: 0.6397913004462495
    speed_gain_rc_per_mps: 28.291400409719202
    k_x: 0.9483827916196971
    k_y: 0.6349842915389977
    k_theta: 1.0843412544843214
    window_s: 1.825579330348309
    min_gap_m: 0.92709207617146
  train_score: 0.7144622845812441
  val_score: 0.5228539614391077
  val_episodes: 54
  val_success: 0.7037037037037037
- setting: trial 21
  params:
    tracker:
      accel_noise_mps2: 0.2691406728830082
      gate_chi2: 9.608190970946024
      lost_after_s: 2.2016958893132026
    lost_target:
      forecast_s: 0.8587103215925191
    speed_gain_rc_per_mps: 25.4713848057957
    k_x: 1.1319223331719885
    k_y: 0.5149868481006019
    k_theta: 1.1562133197330124
    window_s: 1.4102821304634034
    min_gap_m: 0.9561107260833057
  train_score: 0.707698688330453
  val_score: 0.7856310869258322
  val_episodes: 54
  val_success: 0.8518518518518519
