# The demo route with a query whose speed varies along the route between 0.7 and 1.4 reference
# frames per query frame (data.synthetic.query_speed_min/max), for velocity-tolerant matching
# (README "Velocity-tolerant matching"). The query's frame count follows from its drive (3062
# frames for seed 7), so its split ranges are the query frames whose nearest reference frame lies
# in the reference range (computed once for this seed from the `synth` output).
name: velocity-sim
seed: 123
device: cpu
threads: 0

data:
  source: synthetic
  synthetic:
    seed: 7
    reference_frames: 3000
    dim: 128
    query_speed_min: 0.7
    query_speed_max: 1.4
  splits:
    train: {reference: [0, 2000], query: [0, 2044]}
    val:   {reference: [2000, 2400], query: [2044, 2467]}
    test:  {reference: [2400, 3000], query: [2467, 3062]}
  radius:
    eval: 4            # metres: a match within two frames
    train_positive: 4
    train_negative: 20

model:
  out_dim: 0
  init: identity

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
  velocities: [1.0]    # --set eval.velocities=[0.8,1,1.25,1.5,2] for velocity-tolerant matching
