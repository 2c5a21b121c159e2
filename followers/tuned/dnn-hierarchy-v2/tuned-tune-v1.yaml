follower: dnn-hierarchy-v2
suite: tune-v1
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 20
params:
  supervisor:
    steering_threshold_rc: 59.5026263557643
    throttle_window: 11
    rn_search_max_s: 2.8895582122339474
    sweep_timeout_s: 14.873398539295227
val_score: 0.5901647984693763
default_val_score: 0.5282694787696267
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.5282694787696267
  val_episodes: 54
  val_success: 0.6481481481481481
- setting: trial 20
  params:
    supervisor:
      steering_threshold_rc: 59.5026263557643
      throttle_window: 11
      rn_search_max_s: 2.8895582122339474
      sweep_timeout_s: 14.873398539295227
  train_score: 0.8611797972784085
  val_score: 0.5901647984693763
  val_episodes: 54
  val_success: 0.6851851851851852
- setting: trial 2
  params:
    supervisor:
      steering_threshold_rc: 58.18313802505146
      throttle_window: 9
      rn_search_max_s: 2.437657602823194
      sweep_timeout_s: 11.991213635799376
  train_score: 0.8608535045421049
  val_score: 0.5873572475795755
  val_episodes: 54
  val_success: 0.6851851851851852
- setting: trial 22
  params:
    supervisor:
      steering_threshold_rc: 58.56140915333538
      throttle_window: 11
      rn_search_max_s: 2.7483933376648433
      sweep_timeout_s: 14.656167676938011
  train_score: 0.8604793466416476
  val_score: 0.5728162346780825
  val_episodes: 54
  val_success: 0.6666666666666666
