# Table 3 of the paper: comparison with other uses of sequences, every trained model trained on
# the other city (Oxford <-> Brisbane): single frames, the sequential descriptors (Smoothing,
# Delta, SeqNet S5), sequence matching (raw, S1, SeqMatchNet) and hierarchical retrieval (the S5
# row's SeqNet shortlists 20 windows, the row's model re-ranks them); the graph-based matchers
# are listed below with the reason.
title: "Table 3: comparison with other approaches, trained on the other city (Recall@1/5/20)"
base:
  eval: {seq_len: 5}
datasets:
  oxford:   {label: Oxford, release: oxford-v1.0, stand_ins: [oxford-sim]}
  brisbane: {label: Brisbane, stand_ins: [brisbane-sim]}   # not in the authors' release
columns:
  - {name: Oxford, test: oxford}
  - {name: Brisbane, test: brisbane}
rows:
  - name: "No sequence: NetVLAD"
    train: none
    set: {eval.seq_len: 1}
    published: {Oxford: 0.47/0.70/0.85, Brisbane: 0.20/0.28/0.41}
  - name: "Sequential descriptor: Smoothing"
    train: none
    set: {model.kind: smoothing}
    published: {Oxford: 0.59/0.72/0.85, Brisbane: 0.20/0.25/0.32}
  - name: "Sequential descriptor: Delta"
    train: none
    set: {model.kind: delta}
    published: {Oxford: 0.37/0.55/0.74, Brisbane: 0.20/0.33/0.50}
  - name: "Sequential descriptor: SeqNet (S5)"
    train_for: {oxford: brisbane, brisbane: oxford}
    # The SeqNet paper's setting for Oxford: L = 5, w = 3, the release's random init.
    set: {model.kind: seqnet, model.kernel_size: 3, model.init: random}
    published: {Oxford: 0.62/0.76/0.88, Brisbane: 0.32/0.40/0.55}
  - name: "Sequence matching: NetVLAD"
    train: none
    published: {Oxford: 0.67/0.79/0.90, Brisbane: 0.21/0.27/0.37}
  - name: "Sequence matching: S1"
    train_for: {oxford: brisbane, brisbane: oxford}
    # SeqNet's S1: a Conv1d of width 1 over windows of one frame (a learnt affine map), trained
    # on single frames, then used with sequence matching at L = 5.
    set: {model.kind: seqnet, model.kernel_size: 1, model.init: random, train.seq_len: 1}
    published: {Oxford: 0.71/0.83/0.93, Brisbane: 0.28/0.36/0.48}
  - name: "Sequence matching: SeqMatchNet"
    train_for: {oxford: brisbane, brisbane: oxford}
    published: {Oxford: 0.70/0.84/0.94, Brisbane: 0.29/0.38/0.50}
  - name: "Hierarchical: HVPR (S5, S1)"
    train_for: {oxford: brisbane, brisbane: oxford}
    set: {model.kind: seqnet, model.kernel_size: 1, model.init: random, train.seq_len: 1}
    shortlist: "Sequential descriptor: SeqNet (S5)"
    published: {Oxford: 0.71/0.82/0.88, Brisbane: 0.29/0.40/0.55}
  - name: "Hierarchical: HVPR (S5, SeqMatchNet)"
    train_for: {oxford: brisbane, brisbane: oxford}
    shortlist: "Sequential descriptor: SeqNet (S5)"
    published: {Oxford: 0.71/0.82/0.88, Brisbane: 0.30/0.40/0.55}
not_implemented:
  - {name: "S1 + GISM", reason: "graph-based sequence search, a different matcher; not implemented"}
  - {name: "S1 + GRH", reason: "LSH graph relocalisation, a different matcher; not implemented"}
