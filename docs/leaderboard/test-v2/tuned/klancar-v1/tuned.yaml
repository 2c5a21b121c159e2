follower: klancar-v1
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 18
params:
  tracker:
    accel_noise_mps2: 0.5508511418039489
    gate_chi2: 12.28992380974162
    lost_after_s: 2.032099355429591
  lost_target:
    forecast_s: 0.35284559184160413
  speed_gain_rc_per_mps: 29.933968232676424
  k_x: 1.480118115296096
  k_y: 0.5707592495313338
  k_theta: 1.612056557740341
  window_s: 1.517764934064665
  min_gap_m: 0.7858133725822566
val_score: 0.5847074141104761
default_val_score: 0.45227303659453577
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.45227303659453577
  val_episodes: 420
  val_success: 0.6190476190476191
- setting: trial 4
  params:
    tracker:
      accel_noise_mps2: 0.5871655380050541
      gate_chi2: 8.910149486422766
      lost_after_s: 2.183604229003615
    lost_target:
      forecast_s: 0.43249603758439364
    speed_gain_rc_per_mps: 28.33683504059837
    k_x: 1.7319745452959587
    k_y: 1.0226583222263548
    k_theta: 0.7357105516899197
    window_s: 2.2617134036967355
    min_gap_m: 0.8182264625655735
  train_score: 0.56037907637696
  val_score: 0.4490862242644258
  val_episodes: 420
  val_success: 0.580952380952381
- setting: trial 15
  params:
    tracker:
      accel_noise_mps2: 0.47677624981455274
      gate_chi2: 14.60187082225922
      lost_after_s: 2.998342273500008
    lost_target:
      forecast_s: 0.38516775204719045
    speed_gain_rc_per_mps: 35.82127992674714
    k_x: 0.7446380112920717
    k_y: 0.5460535801452508
    k_theta: 3.239380652585703
    window_s: 1.0633032451591704
    min_gap_m: 1.0201916727207259
  train_score: 0.5468270142903816
  val_score: 0.5780418081779715
  val_episodes: 420
  val_success: 0.6547619047619048
- setting: trial 18
  params:
    tracker:
      accel_noise_mps2: 0.5508511418039489
      gate_chi2: 12.28992380974162
      lost_after_s: 2.032099355429591
    lost_target:
      forecast_s: 0.35284559184160413
    speed_gain_rc_per_mps: 29.933968232676424
    k_x: 1.480118115296096
    k_y: 0.5707592495313338
    k_theta: 1.612056557740341
    window_s: 1.517764934064665
    min_gap_m: 0.7858133725822566
  train_score: 0.5413016489324861
  val_score: 0.5847074141104761
  val_episodes: 420
  val_success: 0.6666666666666666
