# Simulated stand-in for the Brisbane City Loop (day reference, night query), much harder than
# Oxford: raw NetVLAD finds 0.20 of the places, and sequences barely help (0.21 / 0.24 / 0.26 at
# L = 5 / 10 / 20 in the paper). What makes errors that sequences cannot average away is a
# strong night-time condition change that drifts only every 300 m: for whole stretches the query
# looks more like some other reference place than its own. Frame noise is as large as Oxford's,
# which keeps Delta descriptors (differences, which cancel a slow drift) as poor as the paper's
# 0.20. A linear map can learn to remove the condition (half of it is Brisbane's own,
# city_condition_share).
# Brisbane's descriptors are not in the authors' release, so this is the only data for its
# columns. Calibrated as oxford-sim is (configs/paper/calibration.yaml).
description: "simulated stand-in for Brisbane City Loop: 2-D route, 2 m spacing, night, harder, radius 20 m"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 12, world_seed: 1000, reference_frames: 6000, dim: 128, frame_spacing: 2.0,
                condition_strength: 1.65, condition_length: 300, appearance_change: 0.3, noise: 0.9,
                aliasing: 0.2}
    splits:
      train: {reference: [0, 2000], query: [0, 2000]}
      val:   {reference: [2000, 2400], query: [2000, 2400]}
      test:  {reference: [2400, 6000], query: [2400, 5990]}
    radius: {eval: 20, train_positive: 5, train_negative: 20}
  train:
    seq_len: 5
    epochs: 5
    optimizer: adam
    lr: 0.0005
    weight_decay: 0.0
    lr_step: 3
