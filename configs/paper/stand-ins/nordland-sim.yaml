# Simulated stand-in for Nordland (summer reference, winter query): one long route localised in
# frames (1-D positions), a seasonal change. Used when data/nordland-64x32 is absent.
description: "simulated stand-in for Nordland: 1-D positions in frames, seasonal change, radius 10 frames"
experiment:
  data:
    source: synthetic
    synthetic: {seed: 13, world_seed: 1000, reference_frames: 3000, dim: 128, frame_spacing: 20.0,
                appearance_length: 100.0, alias_length: 120.0, condition_length: 300.0, query_offset: 70.0,
                condition_strength: 0.9, positions: frames}
    splits:
      train: {reference: [0, 2000], query: [0, 2000]}
      val:   {reference: [2000, 2400], query: [2000, 2400]}
      test:  {reference: [2400, 3000], query: [2400, 2990]}
    radius: {eval: 10, train_positive: 10, train_negative: 40}   # the release's Nordland radii, frames
  train:
    seq_len: 5
    epochs: 5
    optimizer: adam
    lr: 0.0005
    weight_decay: 0.0
    lr_step: 3
