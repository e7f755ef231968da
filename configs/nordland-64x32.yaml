# Real data: the Nordland thumbnails in data/nordland-64x32 (summer reference, winter query;
# position = frame index), as 2048-D patch-normalised descriptors that the loader derives from the
# pixels (data.describe.patch 8). Run from the repository root:
#   ./build/apps/seqmatchnet train configs/nordland-64x32.yaml
name: nordland-64x32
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
    # Frames 0..16 are one frame repeated; training starts at 20. Val picks best.pt
    # (docs/experiments.md); 10 frames (train_negative) between the splits.
    train: {reference: [20, 1300], query: [20, 1300]}
    val:   {reference: [1310, 1490], query: [1310, 1490]}
    test:  {reference: [1500, 1800], query: [1500, 1800]}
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
