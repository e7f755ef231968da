# Simulated stand-in for Oxford RobotCar (day reference, night query): a 2-D route in UTM-like
# metres, a frame every 2 m, a strong condition change. Shares its descriptor space (world_seed)
# with the other city stand-ins, so cross-city cells mean something.
description: "simulated stand-in for Oxford RobotCar: 2-D route, 2 m spacing, day vs night, radius 10 m"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 11, world_seed: 1000, reference_frames: 3000, dim: 128, frame_spacing: 2.0,
                condition_strength: 0.8, noise: 0.8}
    splits:
      train: {reference: [0, 2000], query: [0, 2000]}
      val:   {reference: [2000, 2400], query: [2000, 2400]}
      test:  {reference: [2400, 3000], query: [2400, 2990]}
    radius: {eval: 10, train_positive: 5, train_negative: 20}   # the release's Oxford radii, metres
  train:
    seq_len: 5
    epochs: 5
    optimizer: adam
    lr: 0.0005
    weight_decay: 0.0
    lr_step: 3
