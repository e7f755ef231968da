# Table 3 of the paper: comparison with other uses of sequences, every trained model trained on
# the other city (Oxford <-> Brisbane). We implement the rows that are single-image descriptors
# with or without sequence matching; the others are listed below with the reason.
title: "Table 3: comparison with other approaches, trained on the other city (Recall@1/5/20)"
release_root: ../shared/data/seqnet-release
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
  - name: "Sequence matching: NetVLAD"
    train: none
    published: {Oxford: 0.67/0.79/0.90, Brisbane: 0.21/0.27/0.37}
  - name: "Sequence matching: S1 (single-frame loss and mining)"
    train_for: {oxford: brisbane, brisbane: oxford}
    set: {train.loss: single, train.mining: single}
    published: {Oxford: 0.71/0.83/0.93, Brisbane: 0.28/0.36/0.48}
  - name: "Sequence matching: SeqMatchNet"
    train_for: {oxford: brisbane, brisbane: oxford}
    published: {Oxford: 0.70/0.84/0.94, Brisbane: 0.29/0.38/0.50}
not_implemented:
  - {name: "Sequential descriptor: Smoothing", reason: "a sequential descriptor (averaged NetVLAD), not a sequence-matching method; outside this tool"}
  - {name: "Sequential descriptor: Delta", reason: "a sequential descriptor (Delta Descriptors); outside this tool"}
  - {name: "Sequential descriptor: SeqNet (S5)", reason: "a learnt temporal convolution over descriptors (the SeqNet release); outside this tool"}
  - {name: "S1 + GISM", reason: "graph-based sequence search, a different matcher; not implemented"}
  - {name: "S1 + GRH", reason: "LSH graph relocalisation, a different matcher; not implemented"}
  - {name: "Hierarchical: HVPR (S5, S1) and HVPR (S5, SeqMatchNet)", reason: "needs SeqNet's S5 descriptors for the shortlist"}
