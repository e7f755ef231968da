# The Nordland thumbnails as a user holds them: folders of images (written from
# data/nordland-64x32 by scripts/nordland-to-png.py into runs/nordland-images/), summer reference,
# winter query, described by the built-in patch-normalised descriptor (the same numbers as
# configs/nordland-64x32.yaml derives from the pixels) and cached in runs/descriptor-cache.
# docs/images.md walks through it: scripts/nordland-to-png.py, then
#   ./build/apps/seqmatchnet train configs/nordland-images.yaml
name: nordland-images
seed: 123

data:
  source: files
  reference:
    images: runs/nordland-images/summer
    positions: runs/nordland-images/positions.npy
  query:
    images: runs/nordland-images/winter
    positions: runs/nordland-images/positions.npy
  describe:
    method: patchnorm
    size: [64, 32]
    patch: 8
  splits:
    # Those of configs/nordland-64x32.yaml: frames 0..16 are one frame repeated, training starts
    # at 20; val picks best.pt.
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
