#include "seqmatchnet/model/archive_digest.h"

#include <torch/csrc/jit/serialization/pickle.h>

#include "seqmatchnet/common/sha256.h"

namespace seqmatchnet {

namespace {

std::string tensor_digest(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kCPU).contiguous();
  std::string header = "tensor " + std::string(c.dtype().name()) + " [";
  for (int64_t i = 0; i < c.dim(); ++i) header += (i ? "," : "") + std::to_string(c.size(i));
  header += "]\n";
  Sha256 h;
  h.update(header);
  h.update(c.data_ptr(), static_cast<size_t>(c.numel()) * c.element_size());
  return h.hex_digest();
}

std::string value_digest(const c10::IValue& v) {
  Sha256 h;
  h.update("value " + std::string(v.tagKind()) + "\n");
  const std::vector<char> bytes = torch::jit::pickle(v);
  h.update(bytes.data(), bytes.size());
  return h.hex_digest();
}

void walk_archive(torch::serialize::InputArchive& archive, const std::string& prefix, const std::set<std::string>& skip,
          std::map<std::string, std::string>& out) {
  for (const std::string& key : archive.keys()) {
    if (skip.count(key)) continue;
    torch::serialize::InputArchive nested;
    if (archive.try_read(key, nested)) {
      walk_archive(nested, prefix + key + ".", {}, out);
      continue;
    }
    c10::IValue value;
    archive.read(key, value);
    out[prefix + key] = value.isTensor() ? tensor_digest(value.toTensor()) : value_digest(value);
  }
}

}  // namespace

std::map<std::string, std::string> archive_digests(torch::serialize::InputArchive& archive,
                                                   const std::set<std::string>& skip) {
  std::map<std::string, std::string> out;
  walk_archive(archive, "", skip, out);
  return out;
}

void copy_archive(torch::serialize::InputArchive& from, torch::serialize::OutputArchive& to,
                  const std::set<std::string>& skip) {
  for (const std::string& key : from.keys()) {
    if (skip.count(key)) continue;
    torch::serialize::InputArchive nested;
    if (from.try_read(key, nested)) {
      torch::serialize::OutputArchive copy(to.compilation_unit());
      copy_archive(nested, copy);
      to.write(key, copy);
      continue;
    }
    c10::IValue value;
    from.read(key, value);
    if (value.isTensor()) {
      to.write(key, value.toTensor());
    } else {
      to.write(key, value);
    }
  }
}

}  // namespace seqmatchnet
