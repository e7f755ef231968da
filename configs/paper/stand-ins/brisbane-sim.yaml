# Simulated stand-in for the Brisbane City Loop (day reference, night query), harder than Oxford:
# a stronger night-time change, more noise, more look-alike stretches. Brisbane's descriptors
# are not in the authors' release, so this is the only data for its columns.
description: "simulated stand-in for Brisbane City Loop: 2-D route, 2 m spacing, night, harder, radius 20 m"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 12, world_seed: 1000, reference_frames: 3000, dim: 128, frame_spacing: 2.0,
                condition_strength: 1.2, appearance_change: 1.0, noise: 1.3, aliasing: 0.4}
    splits:
      train: {reference: [0, 2000], query: [0, 2000]}
      val:   {reference: [2000, 2400], query: [2000, 2400]}
      test:  {reference: [2400, 3000], query: [2400, 2990]}
    radius: {eval: 20, train_positive: 5, train_negative: 20}
  train:
    seq_len: 5
    epochs: 5
    optimizer: adam
    lr: 0.0005
    weight_decay: 0.0
    lr_step: 3
