follower: l-psi-v1
suite: tune-v2
budget:
  trials: 24
  episodes: 16
  top: 3
  chunks: 4
  seed: 0
  val_walks: 0
chosen: trial 1
params:
  tracker:
    accel_noise_mps2: 0.6308104993913592
    gate_chi2: 17.06782291990406
    lost_after_s: 1.7280162833328423
  lost_target:
    forecast_s: 1.5496980344066513
  speed_gain_rc_per_mps: 37.39588234024313
  separation_gain_per_s: 0.24242359249562032
  bearing_gain_per_s: 0.2532223316692518
  heading_speed_mps: 0.06920747756830943
  min_gap_m: 1.0995719073287629
val_score: 0.6348859970316196
default_val_score: 0.6322329397258646
rescored:
- setting: default
  params: {}
  train_score: null
  val_score: 0.6322329397258646
  val_episodes: 420
  val_success: 0.7380952380952381
- setting: trial 3
  params:
    tracker:
      accel_noise_mps2: 3.3890079898132055
      gate_chi2: 10.40851189090264
      lost_after_s: 1.4195872379744139
    lost_target:
      forecast_s: 0.8820223466301793
    speed_gain_rc_per_mps: 32.09817913019758
    separation_gain_per_s: 0.6878669038001535
    bearing_gain_per_s: 0.9323096817922781
    heading_speed_mps: 0.06785031041453739
    min_gap_m: 0.9705812982455262
  train_score: 0.5890020831901303
  val_score: 0.6027100426544684
  val_episodes: 420
  val_success: 0.6880952380952381
- setting: trial 1
  params:
    tracker:
      accel_noise_mps2: 0.6308104993913592
      gate_chi2: 17.06782291990406
      lost_after_s: 1.7280162833328423
    lost_target:
      forecast_s: 1.5496980344066513
    speed_gain_rc_per_mps: 37.39588234024313
    separation_gain_per_s: 0.24242359249562032
    bearing_gain_per_s: 0.2532223316692518
    heading_speed_mps: 0.06920747756830943
    min_gap_m: 1.0995719073287629
  train_score: 0.5481942166878891
  val_score: 0.6348859970316196
  val_episodes: 420
  val_success: 0.7071428571428572
- setting: trial 23
  params:
    tracker:
      accel_noise_mps2: 1.9544199746002169
      gate_chi2: 11.509891582615444
      lost_after_s: 1.5668934029419317
    lost_target:
      forecast_s: 1.7124053733187816
    speed_gain_rc_per_mps: 39.54902545725217
    separation_gain_per_s: 0.22980346527342543
    bearing_gain_per_s: 0.36377048843580617
    heading_speed_mps: 0.09490295112665327
    min_gap_m: 1.0423370378813321
  train_score: 0.5481484560999705
  val_score: 0.5660521042730917
  val_episodes: 420
  val_success: 0.6452380952380953
