# Simulated stand-in for Mapillary SLS, melbourne: many short sequences with bounds (no window crosses
# one), 2-D positions in metres, a strong condition change drifting every 100 m. Calibrated to
# the paper's one raw MSLS row (Table 2, Amman: Recall@1 0.25 with sequence matching at L = 5);
# melbourne has no published raw row and takes amman's settings with its own seed.
# configs/paper/calibration.yaml measures it.
description: "simulated stand-in for MSLS melbourne: 120 short sequences, 2-D route, radius 20 m"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 15, world_seed: 1000, reference_frames: 6000, dim: 128, frame_spacing: 2.0,
                num_sequences: 120, condition_strength: 1.1, condition_length: 100, noise: 0.8}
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
