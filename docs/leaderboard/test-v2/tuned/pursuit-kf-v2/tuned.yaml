follower: pursuit-kf-v2
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 10
params:
  people:
    appearance_weight: 0.44033718172398195
    descriptor_gate: 0.30877690603257
    reid_distance: 0.09531507820552566
    delete_after_s: 0.9712510614565057
  crowd:
    hidden_keep_s: 8.472561199082508
    yield_margin_m: 0.15416271612814175
  tracker:
    accel_noise_mps2: 2.555209566439854
    gate_chi2: 19.42918029963832
    lost_after_s: 2.3933128650577413
  lost_target:
    forecast_s: 1.745785968917383
  speed_gain_rc_per_mps: 14.970721200710909
  lookahead_min_m: 1.9454203561601506
  lookahead_gain_s: 1.4629678580695138
  integral_weight: 0.8903133523745421
  gap_weight: 19.567904666254474
  rate_weight: 0.37146089293244444
  accel_weight: 1.6777763468479667
val_score: 0.7432451416704712
default_val_score: 0.7396077141601625
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.7396077141601625
  val_episodes: 420
  val_success: 0.7952380952380952
- setting: trial 10
  params:
    people:
      appearance_weight: 0.44033718172398195
      descriptor_gate: 0.30877690603257
      reid_distance: 0.09531507820552566
      delete_after_s: 0.9712510614565057
    crowd:
      hidden_keep_s: 8.472561199082508
      yield_margin_m: 0.15416271612814175
    tracker:
      accel_noise_mps2: 2.555209566439854
      gate_chi2: 19.42918029963832
      lost_after_s: 2.3933128650577413
    lost_target:
      forecast_s: 1.745785968917383
    speed_gain_rc_per_mps: 14.970721200710909
    lookahead_min_m: 1.9454203561601506
    lookahead_gain_s: 1.4629678580695138
    integral_weight: 0.8903133523745421
    gap_weight: 19.567904666254474
    rate_weight: 0.37146089293244444
    accel_weight: 1.6777763468479667
  train_score: 0.8031793672041471
  val_score: 0.7432451416704712
  val_episodes: 420
  val_success: 0.8023809523809524
- setting: trial 15
  params:
    people:
      appearance_weight: 0.49144470951453983
      descriptor_gate: 0.18144463023807594
      reid_distance: 0.09758233320576576
      delete_after_s: 0.36993901550965946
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
    lookahead_min_m: 1.8630636024205014
    lookahead_gain_s: 1.4494823158971892
    integral_weight: 0.9131601542070809
    gap_weight: 12.718919359219111
    rate_weight: 0.3221874999711036
    accel_weight: 1.359629442949045
  train_score: 0.801871645705198
  val_score: 0.7244742481243691
  val_episodes: 420
  val_success: 0.7880952380952381
- setting: trial 18
  params:
    people:
      appearance_weight: 0.3616468465959983
      descriptor_gate: 0.19635182960422753
      reid_distance: 0.06433913843485865
      delete_after_s: 0.5816169306317474
    crowd:
      hidden_keep_s: 8.44279423848512
      yield_margin_m: 0.1966408589189278
    tracker:
      accel_noise_mps2: 3.2716573133751314
      gate_chi2: 14.90733249448112
      lost_after_s: 1.9449293396135263
    lost_target:
      forecast_s: 2.136277968027777
    speed_gain_rc_per_mps: 11.38803962741561
    lookahead_min_m: 2.2362977596797626
    lookahead_gain_s: 1.0842538509472046
    integral_weight: 0.8562882984127442
    gap_weight: 18.839393092205977
    rate_weight: 0.38942661654729605
    accel_weight: 4.5125918670905865
  train_score: 0.8009577844424287
  val_score: 0.7251255889925015
  val_episodes: 420
  val_success: 0.7738095238095238
