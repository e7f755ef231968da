# Table 1 of the paper: which metric (single frame or SeqMatch, Eq. 3) defines the triplet loss
# and ranks the mined negatives. Retrieval at test time is sequence matching with L = 5 in every
# cell; each dataset is trained and tested on its own train/test split.
title: "Table 1: loss type x mining type (Recall@1/5/20, L = 5)"
base:
  eval: {seq_len: 5}
datasets:
  oxford:   {label: Oxford, release: oxford-v1.0, stand_ins: [oxford-sim]}
  nordland: {label: Nordland, release: nordland-sw, stand_ins: [nordland-64x32, nordland-sim]}
  brisbane: {label: Brisbane, stand_ins: [brisbane-sim]}   # not in the authors' release
columns:
  - {name: Oxford, test: oxford}
  - {name: Nordland, test: nordland}
  - {name: Brisbane, test: brisbane}
rows:
  - name: Single / Single
    set: {train.loss: single, train.mining: single}
    published: {Oxford: 0.76/0.89/0.97, Nordland: 0.59/0.75/0.86, Brisbane: 0.50/0.62/0.75}
  - name: SeqMatch / Single
    set: {train.loss: seqmatch, train.mining: single}
    published: {Oxford: 0.79/0.90/0.97, Nordland: 0.61/0.76/0.87, Brisbane: 0.51/0.62/0.74}
  - name: Single / SeqMatch
    set: {train.loss: single, train.mining: seqmatch}
    published: {Oxford: 0.76/0.89/0.97, Nordland: 0.66/0.81/0.91, Brisbane: 0.51/0.63/0.75}
  - name: SeqMatch / SeqMatch
    set: {train.loss: seqmatch, train.mining: seqmatch}
    published: {Oxford: 0.78/0.89/0.97, Nordland: 0.66/0.81/0.91, Brisbane: 0.51/0.63/0.75}
