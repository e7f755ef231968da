# Simulated stand-in for Mapillary SLS, amman: many short sequences with bounds (no window crosses
# one), 2-D positions in metres.
description: "simulated stand-in for MSLS amman: 60 short sequences, 2-D route, radius 20 m"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 14, world_seed: 1000, reference_frames: 3000, dim: 128, frame_spacing: 2.0,
                num_sequences: 60}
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
