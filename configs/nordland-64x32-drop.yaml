# Nordland with a faster, uneven query: 30% of the winter frames of each split dropped at random
# (data.query_frame_drop), so the query runs ~1.4x faster than the summer map with gaps of 1-4+
# frames; for velocity-tolerant matching (README "Velocity-tolerant matching").
# Real data: the Nordland thumbnails in data/nordland-64x32 (summer reference, winter query,
# 2048-D patch-normalised descriptors derived from the pixels; position = frame index). Run from
# the repository root: ./build/apps/seqmatchnet train configs/nordland-64x32-drop.yaml
name: nordland-64x32-drop
seed: 123

data:
  source: files
  reference:
    pixels: data/nordland-64x32/summer_pixels.npy
    positions: data/nordland-64x32/summer_positions.npy
  query:
    pixels: data/nordland-64x32/winter_pixels.npy
    positions: data/nordland-64x32/winter_positions.npy
  splits:
    # Frames 0..16 are one frame repeated; training starts at 20.
    train: {reference: [20, 1500], query: [20, 1500]}
    test:  {reference: [1500, 1800], query: [1500, 1800]}
  query_frame_drop: 0.3
  query_frame_drop_seed: 1
  radius:
    eval: 2              # frames
    train_positive: 2
    train_negative: 10

model:
  init: identity

train:
  seq_len: 5
  loss: seqmatch
  mining: seqmatch
  epochs: 5
  optimizer: adam
  lr: 0.0001
  weight_decay: 0.0
  lr_step: 3

eval:
  seq_len: 5
  radii: [1, 2, 5, 10, 20]
  velocities: [1.0]    # --set eval.velocities=[0.8,1,1.25,1.5,2] for velocity-tolerant matching
