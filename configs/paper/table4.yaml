# Table 4 of the paper: effect of the sequence length L, tested on each city with a model
# trained on the other city. The trained model uses the same L in training as in the test.
title: "Table 4: effect of sequence length L, trained on the other city (Recall@1/5/20)"
base: {}
datasets:
  oxford:   {label: Oxford, release: oxford-v1.0, stand_ins: [oxford-sim]}
  brisbane: {label: Brisbane, stand_ins: [brisbane-sim]}   # not in the authors' release
columns:
  - {name: Oxford L=5, test: oxford, set: {eval.seq_len: 5, train.seq_len: 5}}
  - {name: Oxford L=10, test: oxford, set: {eval.seq_len: 10, train.seq_len: 10}}
  - {name: Oxford L=20, test: oxford, set: {eval.seq_len: 20, train.seq_len: 20}}
  - {name: Brisbane L=5, test: brisbane, set: {eval.seq_len: 5, train.seq_len: 5}}
  - {name: Brisbane L=10, test: brisbane, set: {eval.seq_len: 10, train.seq_len: 10}}
  - {name: Brisbane L=20, test: brisbane, set: {eval.seq_len: 20, train.seq_len: 20}}
rows:
  - name: NV + Seq. Matching
    train: none
    published: {Oxford L=5: 0.67/0.79/0.90, Oxford L=10: 0.79/0.86/0.93, Oxford L=20: 0.92/0.94/0.96,
                Brisbane L=5: 0.21/0.27/0.37, Brisbane L=10: 0.24/0.28/0.37, Brisbane L=20: 0.26/0.30/0.40}
  - name: SeqMatchNet
    train_for: {oxford: brisbane, brisbane: oxford}
    published: {Oxford L=5: 0.70/0.82/0.88, Oxford L=10: 0.84/0.92/0.96, Oxford L=20: 0.94/0.97/0.99,
                Brisbane L=5: 0.29/0.38/0.50, Brisbane L=10: 0.31/0.40/0.52, Brisbane L=20: 0.38/0.46/0.55}
  - name: SeqNet (S_L, w = 3)
    train_for: {oxford: brisbane, brisbane: oxford}
    # Trained and tested at the column's L, as the other rows; w = 3 and the release's init.
    set: {model.kind: seqnet, model.kernel_size: 3, model.init: random}
    published: {Oxford L=5: 0.62/0.76/0.88, Oxford L=10: 0.64/0.75/0.88, Oxford L=20: 0.58/0.71/0.85,
                Brisbane L=5: 0.32/0.40/0.55, Brisbane L=10: 0.33/0.39/0.52, Brisbane L=20: 0.32/0.37/0.47}
