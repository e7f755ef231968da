"""Loads a seqmatchnet TorchScript export in Python and checks it against C++ outputs.

usage: check_export.py MODEL.pt INPUT_REF.npy INPUT_QUERY.npy EXPECTED_EMBED.npy EXPECTED_MATCH.npy SEQ_LEN [EXPECTED.json]
Exit 0 when forward() and match() reproduce the C++ results, verify() holds, the checksums
agree with hashlib and (given EXPECTED.json) the provenance attributes have the expected values;
1 otherwise.
"""
import hashlib
import json
import sys

import numpy as np
import torch


def check_provenance(model, expected_path: str) -> bool:
    ok = True
    with open(expected_path) as f:
        expected = json.load(f)
    if not model.verify():
        print("verify() is False on the intact export")
        ok = False
    for name in ("weight", "bias"):
        digest = hashlib.sha256(getattr(model, name).detach().contiguous().numpy().tobytes()).hexdigest()
        if model.parameter_sha256[name] != digest:
            print(f"parameter_sha256[{name}] differs from hashlib's")
            ok = False
    if hashlib.sha256(model.provenance.encode("utf-8")).hexdigest() != model.metadata_sha256:
        print("metadata_sha256 differs from hashlib's of provenance")
        ok = False
    provenance = json.loads(model.provenance)
    for key in ("seqmatchnet_version", "training_config", "training_data", "best_epoch"):
        if getattr(model, key) != expected[key]:
            print(f"{key}: {getattr(model, key)!r} != {expected[key]!r}")
            ok = False
    for key in ("val_recall", "test_recall"):
        got = {str(n): r for n, r in getattr(model, key).items()}
        if got != expected[key] or provenance[key] != expected[key]:
            print(f"{key}: {got} != {expected[key]}")
            ok = False
    # The checksum is recomputed from the parameters: damage in memory is seen.
    original = float(model.weight[0, 0])
    with torch.no_grad():
        model.weight[0, 0] += 1.0
    if model.verify():
        print("verify() is still True after a weight changed")
        ok = False
    with torch.no_grad():
        model.weight[0, 0] = original
    if not model.verify():
        print("verify() is False after the weight was restored")
        ok = False
    return ok


def main() -> int:
    model_path, ref_path, query_path, embed_path, match_path, seq_len = sys.argv[1:7]
    model = torch.jit.load(model_path)
    ref = torch.from_numpy(np.load(ref_path))
    query = torch.from_numpy(np.load(query_path))
    embed = model(ref).detach().numpy()
    match = model.match(ref, query).detach().numpy()
    ok = True
    if int(model.seq_len) != int(seq_len):
        print(f"seq_len {model.seq_len} != {seq_len}")
        ok = False
    if not np.allclose(embed, np.load(embed_path), atol=1e-5):
        print("forward() differs from C++")
        ok = False
    if not np.allclose(match, np.load(match_path), atol=1e-5):
        print("match() differs from C++")
        ok = False
    batched = model(ref.view(2, -1, ref.shape[1])).detach().numpy()
    if not np.allclose(batched.reshape(embed.shape), embed, atol=1e-5):
        print("forward() on [..., D] differs")
        ok = False
    if len(sys.argv) > 7 and not check_provenance(model, sys.argv[7]):
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
