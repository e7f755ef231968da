# The authors' data release: Oxford RobotCar, 2015-03-17-11-08-44 (day) reference,
# 2014-12-16-18-44-24 (night) query, stereo left every 2 m, NetVLAD 4096-D descriptors. Needs
# seqnet-release/descData/netvlad-pytorch/oxford_{2015-03-17-11-08-44,2014-12-16-18-44-24}_stereo_left.npy
# (published with https://github.com/oravus/seqNet).
# The splits are the frames the struct files name (train has a gap where the test stretch is;
# val = test, as in the release) and the radii are the release's (train positives 5 m,
# negatives 20 m, eval 10 m): data.splits and data.radius are filled in from it.
# Run from the repository root: ./build/apps/seqmatchnet train configs/release/oxford-v1.0.yaml
name: release-oxford-v1.0
seed: 123

data:
  source: seqnet-release
  seqnet_release:
    root: seqnet-release   # where you unpacked the release (descData/, structFiles/); or --set data.seqnet_release.root=DIR
    dataset: oxford-v1.0
    descriptors: netvlad-pytorch
    eval_radius: 0         # 0 = the paper's: 10 m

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
