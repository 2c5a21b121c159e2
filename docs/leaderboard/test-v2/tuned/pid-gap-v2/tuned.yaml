follower: pid-gap-v2
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 15
params:
  people:
    appearance_weight: 0.11058347726980083
    descriptor_gate: 0.47978879353509685
    reid_distance: 0.030869791661020655
    delete_after_s: 0.5089331629349979
  crowd:
    hidden_keep_s: 8.256790613624453
    yield_margin_m: 0.22069868900139286
  tracker:
    accel_noise_mps2: 3.283540653279177
    gate_chi2: 22.425960135109356
    lost_after_s: 2.171334616800291
  lost_target:
    forecast_s: 2.2137438612483455
  speed_gain_rc_per_mps: 10.231400857178425
  kp_rc_per_m: 33.0838516678131
  ki_rc_per_m_s: 19.278318798531274
  kd_rc_s_per_m: 73.05281233656648
  bearing_gain_rc_per_rad: 156.80306571506148
  headway_s: 0.8631916176527207
  max_throttle_rc: 40.34981966752285
val_score: 0.7293607835480473
default_val_score: 0.7036784163493421
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.7036784163493421
  val_episodes: 420
  val_success: 0.7452380952380953
- setting: trial 18
  params:
    people:
      appearance_weight: 0.4335065919257786
      descriptor_gate: 0.5981931168626629
      reid_distance: 0.06427567906509665
      delete_after_s: 1.3732857120749238
    crowd:
      hidden_keep_s: 7.2993503160447055
      yield_margin_m: 0.1338728379182851
    tracker:
      accel_noise_mps2: 2.055730197443629
      gate_chi2: 17.457727776890795
      lost_after_s: 2.2791177279258132
    lost_target:
      forecast_s: 1.7628995194944734
    speed_gain_rc_per_mps: 6.214455545712995
    kp_rc_per_m: 21.823044776724217
    ki_rc_per_m_s: 13.761964503676797
    kd_rc_s_per_m: 68.1265450162296
    bearing_gain_rc_per_rad: 46.690531500854576
    headway_s: 0.859277303838378
    max_throttle_rc: 32.10605152472821
  train_score: 0.9028638828360038
  val_score: 0.6252271563507312
  val_episodes: 420
  val_success: 0.6833333333333333
- setting: trial 15
  params:
    people:
      appearance_weight: 0.11058347726980083
      descriptor_gate: 0.47978879353509685
      reid_distance: 0.030869791661020655
      delete_after_s: 0.5089331629349979
    crowd:
      hidden_keep_s: 8.256790613624453
      yield_margin_m: 0.22069868900139286
    tracker:
      accel_noise_mps2: 3.283540653279177
      gate_chi2: 22.425960135109356
      lost_after_s: 2.171334616800291
    lost_target:
      forecast_s: 2.2137438612483455
    speed_gain_rc_per_mps: 10.231400857178425
    kp_rc_per_m: 33.0838516678131
    ki_rc_per_m_s: 19.278318798531274
    kd_rc_s_per_m: 73.05281233656648
    bearing_gain_rc_per_rad: 156.80306571506148
    headway_s: 0.8631916176527207
    max_throttle_rc: 40.34981966752285
  train_score: 0.766853463071894
  val_score: 0.7293607835480473
  val_episodes: 420
  val_success: 0.7642857142857142
- setting: trial 19
  params:
    people:
      appearance_weight: 0.85006029112365
      descriptor_gate: 0.43044489493480226
      reid_distance: 0.038055876221573734
      delete_after_s: 0.5567353344546903
    crowd:
      hidden_keep_s: 8.204923647111166
      yield_margin_m: 0.26462726288008764
    tracker:
      accel_noise_mps2: 3.1651526983734857
      gate_chi2: 13.033862000765078
      lost_after_s: 1.8943768437272461
    lost_target:
      forecast_s: 2.101514995133316
    speed_gain_rc_per_mps: 12.502972595842396
    kp_rc_per_m: 65.93104362789664
    ki_rc_per_m_s: 19.039884178791446
    kd_rc_s_per_m: 77.66527265352141
    bearing_gain_rc_per_rad: 285.93132395108165
    headway_s: 0.9185346493494334
    max_throttle_rc: 42.18926263946858
  train_score: 0.7076663376785791
  val_score: 0.7289495537275099
  val_episodes: 420
  val_success: 0.7595238095238095
