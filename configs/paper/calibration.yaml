# How hard the data are: every raw row of the paper (NetVLAD with no training: single frame,
# sequence matching at L = 5, 10, 20, and the fixed sequential descriptors) on each dataset's
# test split. Nothing is trained, so this runs in seconds. With --synthetic it measures the
# stand-ins of configs/paper/stand-ins/, whose appearance options are calibrated so that each
# published raw Recall@1 is matched within 0.05 (README "How hard the stand-ins are"); without it,
# the authors' descriptors under --release-root (Brisbane has none there, so it is left out of
# release mode as in the other suites).
title: "Calibration: raw NetVLAD, no training (Recall@1/5/20)"
base: {}
datasets:
  oxford:         {label: Oxford, release: oxford-v1.0, stand_ins: [oxford-sim]}
  brisbane:       {label: Brisbane, stand_ins: [brisbane-sim]}   # not in the authors' release
  msls-amman:     {label: MSLS-Amman, release: msls-amman, stand_ins: [msls-amman-sim]}
  msls-melbourne: {label: MSLS-Melbourne, release: msls-melbourne, stand_ins: [msls-melbourne-sim]}
  nordland:       {label: Nordland, release: nordland-sw, stand_ins: [nordland-64x32, nordland-sim]}
columns:
  - {name: Oxford, test: oxford}
  - {name: Brisbane, test: brisbane}
  - {name: MSLS-Amman, test: msls-amman}
  - {name: MSLS-Melbourne, test: msls-melbourne}
  - {name: Nordland, test: nordland}
# Published: Tables 3 and 4 (Oxford, Brisbane) and Table 2 (MSLS-Amman, L = 5). The paper has no
# raw row for MSLS-Melbourne or Nordland.
rows:
  - name: "Single frame (L = 1)"
    train: none
    set: {eval.seq_len: 1}
    published: {Oxford: 0.47/0.70/0.85, Brisbane: 0.20/0.28/0.41}
  - name: "Sequence matching, L = 5"
    train: none
    set: {eval.seq_len: 5}
    published: {Oxford: 0.67/0.79/0.90, Brisbane: 0.21/0.27/0.37, MSLS-Amman: 0.25/0.34/0.40}
  - name: "Sequence matching, L = 10"
    train: none
    set: {eval.seq_len: 10}
    published: {Oxford: 0.79/0.86/0.93, Brisbane: 0.24/0.28/0.37}
  - name: "Sequence matching, L = 20"
    train: none
    set: {eval.seq_len: 20}
    published: {Oxford: 0.92/0.94/0.96, Brisbane: 0.26/0.30/0.40}
  - name: "Smoothing, L = 5"
    train: none
    set: {eval.seq_len: 5, model.kind: smoothing}
    published: {Oxford: 0.59/0.72/0.85, Brisbane: 0.20/0.25/0.32}
  - name: "Delta, L = 5"
    train: none
    set: {eval.seq_len: 5, model.kind: delta}
    published: {Oxford: 0.37/0.55/0.74, Brisbane: 0.20/0.33/0.50}
