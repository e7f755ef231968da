# The authors' data release: Nordland-clean, summer reference, winter query, NetVLAD 4096-D
# descriptors. Needs seqnet-release/descData/netvlad-pytorch/
# nordland-clean-{summer,winter}.npy (published with https://github.com/oravus/seqNet).
# The release defines the splits (train [0, 15000), test [15100, 18100), val [18200, 21200)) and
# the radii (train positives 10 frames, negatives 40, eval 10): data.splits and data.radius are
# filled in from it, and written into the run folder's config.yaml.
# Run from the repository root: ./build/apps/seqmatchnet train configs/release/nordland-sw.yaml
name: release-nordland-sw
seed: 123

data:
  source: seqnet-release
  seqnet_release:
    root: seqnet-release   # where you unpacked the release (descData/, structFiles/); or --set data.seqnet_release.root=DIR
    dataset: nordland-sw
    descriptors: netvlad-pytorch
    eval_radius: 0         # 0 = the paper's: 10 frames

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
