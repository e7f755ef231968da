# Table 2 of the paper: cross-city generalisation. Each row trains SeqMatchNet (SeqMatch loss and
# mining) on one city and every column tests it on another city's test split, L = 5.
title: "Table 2: cross-city, train on the row's city, test on the column's (Recall@1/5/20, L = 5)"
base:
  eval: {seq_len: 5}
datasets:
  oxford:         {label: Oxford, release: oxford-v1.0, stand_ins: [oxford-sim]}
  brisbane:       {label: Brisbane, stand_ins: [brisbane-sim]}   # not in the authors' release
  msls-amman:     {label: MSLS-Amman, release: msls-amman, stand_ins: [msls-amman-sim]}
  msls-melbourne: {label: MSLS-Melbourne, release: msls-melbourne, stand_ins: [msls-melbourne-sim]}
columns:
  - {name: Oxford, test: oxford}
  - {name: Brisbane, test: brisbane}
  - {name: MSLS-Amman, test: msls-amman}
rows:
  - name: Vanilla NetVLAD + Seq. Matching
    train: none
    published: {Oxford: 0.67/0.79/0.90, Brisbane: 0.21/0.27/0.37, MSLS-Amman: 0.25/0.34/0.40}
  - name: Oxford
    train: oxford
    published: {Oxford: 0.78/0.89/0.97, Brisbane: 0.29/0.38/0.50, MSLS-Amman: 0.26/0.36/0.41}
  - name: Brisbane
    train: brisbane
    published: {Oxford: 0.70/0.84/0.94, Brisbane: 0.51/0.63/0.75, MSLS-Amman: 0.26/0.35/0.41}
  - name: MSLS-Melbourne
    train: msls-melbourne
    published: {Oxford: 0.58/0.72/0.86, Brisbane: 0.22/0.27/0.36, MSLS-Amman: 0.27/0.35/0.40}
