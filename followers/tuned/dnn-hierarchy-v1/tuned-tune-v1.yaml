follower: dnn-hierarchy-v1
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 3
params:
  supervisor:
    steering_threshold_rc: 38.402228054696614
    throttle_window: 19
    rn_search_max_s: 0.49179735713429473
    sweep_timeout_s: 4.481198094926192
val_score: -0.8461719605326155
default_val_score: -0.9333786453667384
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: -0.9333786453667384
  val_episodes: 54
  val_success: 0.037037037037037035
- setting: trial 20
  params:
    supervisor:
      steering_threshold_rc: 44.659879286390975
      throttle_window: 18
      rn_search_max_s: 0.30997283391254077
      sweep_timeout_s: 3.30256790573499
  train_score: -0.7869468461623854
  val_score: -0.8625897693262699
  val_episodes: 54
  val_success: 0.0
- setting: trial 3
  params:
    supervisor:
      steering_threshold_rc: 38.402228054696614
      throttle_window: 19
      rn_search_max_s: 0.49179735713429473
      sweep_timeout_s: 4.481198094926192
  train_score: -0.7890980211607359
  val_score: -0.8461719605326155
  val_episodes: 54
  val_success: 0.0
- setting: trial 4
  params:
    supervisor:
      steering_threshold_rc: 11.010919872016286
      throttle_window: 17
      rn_search_max_s: 2.4010232275645964
      sweep_timeout_s: 17.790206520195923
  train_score: -0.7961981711624821
  val_score: -1.0208550062357276
  val_episodes: 54
  val_success: 0.0
