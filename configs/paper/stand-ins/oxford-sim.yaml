# Simulated stand-in for Oxford RobotCar (day reference, night query): a 2-D route in UTM-like
# metres, a frame every 2 m. Shares its descriptor space (world_seed) with the other city
# stand-ins, so cross-city cells mean something; half its condition change is its own
# (city_condition_share, the default), which a transform learnt in another city leaves in.
# Calibrated (README "How hard the stand-ins are") so that raw NetVLAD's Recall@1 on the test
# split is within 0.05 of the paper's raw rows: 0.47 single frame, 0.67 / 0.79 / 0.92 with
# sequence matching at L = 5 / 10 / 20. Per-frame noise is what sequences average away; the
# condition drifting every 100 m and 30 m look-alike stretches are what they do not.
# configs/paper/calibration.yaml measures it.
description: "simulated stand-in for Oxford RobotCar: 2-D route, 2 m spacing, day vs night, radius 10 m"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 11, world_seed: 1000, reference_frames: 6000, dim: 128, frame_spacing: 2.0,
                noise: 0.82, condition_strength: 0.63, condition_length: 100, aliasing: 0.3, alias_length: 30}
    splits:
      train: {reference: [0, 2000], query: [0, 2000]}
      val:   {reference: [2000, 2400], query: [2000, 2400]}
      test:  {reference: [2400, 6000], query: [2400, 5990]}   # 7 km: a recall this long is a property of the settings, not of a few stretches
    radius: {eval: 10, train_positive: 5, train_negative: 20}   # the release's Oxford radii, metres
  train:
    seq_len: 5
    epochs: 5
    optimizer: adam
    lr: 0.0005
    weight_decay: 0.0
    lr_step: 3
