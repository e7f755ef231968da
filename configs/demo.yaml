# The demo: SeqMatchNet on the embedded route simulator (2-D route, 2 m frame spacing, a
# day/night-like condition change, look-alike stretches, noisy and corrupted frames).
# scripts/demo.sh trains on it and prints raw vs trained Recall@1/5/20 on the test split.
name: demo
seed: 123
device: cpu
threads: 0

data:
  source: synthetic
  synthetic:
    seed: 7
    reference_frames: 3000
    dim: 128
  splits:
    train: {reference: [0, 2000], query: [0, 2000]}
    val:   {reference: [2000, 2400], query: [2000, 2400]}
    test:  {reference: [2400, 3000], query: [2400, 2990]}
  radius:
    eval: 4            # metres: a match within two frames
    train_positive: 4
    train_negative: 20

model:
  out_dim: 0           # keep D
  init: identity       # start from the raw descriptors

train:
  seq_len: 5
  loss: seqmatch
  mining: seqmatch
  epochs: 5
  optimizer: adam
  lr: 0.0005
  weight_decay: 0.0
  lr_step: 3

eval:
  seq_len: 5
  recall_at: [1, 5, 10, 20, 100]
