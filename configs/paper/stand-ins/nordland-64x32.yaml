# Stand-in for Nordland built from real frames: data/nordland-64x32 (the first 1800 frames of the
# route, summer reference, winter query, 64x32 thumbnails, as patch-normalised 2048-D descriptors
# derived from the pixels). Localisation radius in frames, as the paper does for Nordland.
description: "Nordland 64x32 real frames, patch-normalised, summer vs winter"
experiment:
  data:
    source: files
    reference:
      pixels: data/nordland-64x32/summer_pixels.npy
      positions: data/nordland-64x32/summer_positions.npy
    query:
      pixels: data/nordland-64x32/winter_pixels.npy
      positions: data/nordland-64x32/winter_positions.npy
    splits:
      train: {reference: [20, 1500], query: [20, 1500]}
      test:  {reference: [1500, 1800], query: [1500, 1800]}
    radius: {eval: 10, train_positive: 10, train_negative: 40}   # the release's Nordland radii
  train:
    seq_len: 5
    epochs: 3
    optimizer: adam
    lr: 0.0001
    weight_decay: 0.0
    lr_step: 3
