#pragma once
// SHA-256 digests of every entry of a LibTorch archive (torch::serialize), and a copy of one
// archive into another: what checkpoint checksums are built from.
//
// An entry's path joins the keys from the top with '.': "model.linear.weight",
// "optimizer.param_groups/0/options.lr", "dims". Its digest is SHA-256 over
//   tensors:           "tensor <dtype> <sizes>\n" and the raw bytes (contiguous, CPU; the
//                      machine's byte order, like the archive itself)
//   other values:      "value <kind>\n" and their pickle (numbers, strings, lists the
//                      optimiser stores)
// and nested archives contribute their entries. The walk is the same whether the archive was
// just written (and read back from memory) or read from a file, so digests of a file compare
// with those computed when it was saved.

#include <map>
#include <set>
#include <string>

#include <torch/torch.h>

namespace seqmatchnet {

// path -> 64 hex digits, for every entry of `archive` except the top-level keys in `skip`.
std::map<std::string, std::string> archive_digests(torch::serialize::InputArchive& archive,
                                                   const std::set<std::string>& skip = {});

// Writes every entry of `from` (but the top-level keys in `skip`) into `to`, nested archives
// included, so that a checkpoint can be re-saved with changed metadata without knowing how the
// optimiser laid out its state.
void copy_archive(torch::serialize::InputArchive& from, torch::serialize::OutputArchive& to,
                  const std::set<std::string>& skip = {});

}  // namespace seqmatchnet
