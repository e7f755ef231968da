# The authors' data release: Mapillary Street-Level Sequences, Melbourne, database reference and
# query traversals, NetVLAD 4096-D descriptors. Needs
# seqnet-release/descData/netvlad-pytorch/msls_melbourne_{database,query}.npy
# (published with https://github.com/oravus/SeqMatchNet).
# A city is one split: train = val = test = every frame (the release trains on one city and
# tests on another: evaluate a checkpoint with a config for another city, e.g. msls-austin).
# Windows stay inside the release's sequence bounds. Radii from the struct file: train positives
# and negatives 10 m; eval 20 m (the paper's).
# Run from the repository root: ./build/apps/seqmatchnet train configs/release/msls-melbourne.yaml
name: release-msls-melbourne
seed: 123

data:
  source: seqnet-release
  seqnet_release:
    root: seqnet-release   # where you unpacked the release (descData/, structFiles/); or --set data.seqnet_release.root=DIR
    dataset: msls-melbourne
    descriptors: netvlad-pytorch
    eval_radius: 0         # 0 = the paper's: 20 m

model:
  out_dim: 4096            # the release's default
  init: random             # the release starts from a random fully connected layer

# The release's training defaults: SGD lr 0.001, momentum 0.9, weight decay 0.001, halved every
# 5 epochs, 16 queries per batch, margin 0.1 (the release picks its best checkpoint by validation
# Recall@5; ours by val PR-AUC, docs/experiments.md#which-epoch-is-bestpt).
train:
  seq_len: 5
  loss: seqmatch
  mining: seqmatch
  epochs: 50
  batch_size: 16
  optimizer: sgd
  lr: 0.001
  momentum: 0.9
  weight_decay: 0.001
  lr_step: 5
  lr_gamma: 0.5

eval:
  seq_len: 5
  recall_at: [1, 5, 10, 20, 100]
