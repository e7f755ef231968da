#include "seqmatchnet/model/export.h"

#include <torch/script.h>

#include "seqmatchnet/model/export_metadata.h"
#include "seqmatchnet/model/export_online.h"
#include "seqmatchnet/runtime/error_line.h"

#include <filesystem>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/sha256.h"
#include "seqmatchnet/common/zip_check.h"
#include "seqmatchnet/provenance/build_info.h"
#include "seqmatchnet/provenance/host_info.h"

namespace seqmatchnet {

namespace {

// TorchScript source of the exported module. Only aten builtins, so it compiles without Python.
constexpr const char* kTransformSource = R"JIT(
def forward(self, x: Tensor) -> Tensor:
    y = torch.matmul(x, self.weight.t()) + self.bias
    norm = torch.linalg_vector_norm(y, 2.0, [-1], True)
    return y / torch.clamp_min(norm, 1e-12)

def match(self, reference: Tensor, query: Tensor) -> Tensor:
    assert reference.size(0) >= self.seq_len and query.size(0) >= self.seq_len, "match: reference and query need at least seq_len frames each"
    return self.sequence_distances(self.forward(reference), self.forward(query))

def compute_checksum(self) -> str:
    shape = "shape:" + str(self.in_dim) + ":" + str(self.out_dim) + ":" + str(self.seq_len) + ";"
    return self.tensor_checksum("weight", self.weight) + self.tensor_checksum("bias", self.bias) + shape
)JIT";

}  // namespace

// Eq. 4 of two traversals' L2-normalised descriptors, with the release's borders: what match()
// of every frame-model export returns.
const char* const kSequenceDistanceSource = R"JIT(
def window_starts(self, n: int) -> Tensor:
    half = self.seq_len // 2
    starts = torch.arange(n) - half
    return torch.clamp(starts, 0, n - self.seq_len)

def sequence_distances(self, r: Tensor, q: Tensor) -> Tensor:
    single = torch.sqrt(torch.clamp_min(2.0 - 2.0 * torch.matmul(r, q.t()), 0.0))
    kernel = torch.eye(self.seq_len, dtype=single.dtype, device=single.device) / float(self.seq_len)
    valid = torch.conv2d(single.unsqueeze(0).unsqueeze(0), kernel.unsqueeze(0).unsqueeze(0))[0, 0]
    rows = self.window_starts(r.size(0)).to(single.device)
    cols = self.window_starts(q.size(0)).to(single.device)
    return valid.index_select(0, rows).index_select(1, cols)
)JIT";

// The checksum methods every export has; compute_checksum() is the module's own.
const char* const kChecksumSource = R"JIT(
def tensor_checksum(self, name: str, t: Tensor) -> str:
    # Each float32 value as an exact integer w_i: frexp's mantissa times 2^24 (exact: 24
    # significant bits) and its exponent, side by side. Then s1 = sum w_i * i and
    # s2 = sum w_i * i^2 (i from 1) modulo the prime p = 2^31 - 1. A flipped bit changes w_i by
    # a power of two, or negates the mantissa, never by a multiple of p: both sums change.
    # (TorchScript compiled from C++ has no view(dtype), which would give the raw bits.)
    # In chunks, so that the int64 temporaries stay small. dtypes as c10::ScalarType numbers.
    int64 = 4
    p = 2147483647
    flat = t.detach().cpu().contiguous().reshape(-1)
    n = flat.numel()
    s1 = 0
    s2 = 0
    chunk = 1048576
    for start in range(0, n, chunk):
        stop = min(start + chunk, n)
        mantissa, exponent = torch.frexp(flat[start:stop])
        w = ((mantissa * 16777216.0).to(int64) + 16777216) * 1024 + (exponent.to(int64) + 512)
        x = w % p
        i = (torch.arange(start, stop, dtype=int64) + 1) % p
        s1 = (s1 + int(((x * i) % p).sum())) % p
        s2 = (s2 + int(((x * ((i * i) % p)) % p).sum())) % p
    return name + ":" + str(n) + ":" + str(s1) + ":" + str(s2) + ";"

def verify(self) -> bool:
    return self.compute_checksum() == self.checksum
)JIT";

namespace {

std::string tensor_sha256(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().to(torch::kCPU).contiguous();
  Sha256 h;
  h.update(c.data_ptr(), static_cast<size_t>(c.numel()) * c.element_size());
  return h.hex_digest();
}

c10::Dict<std::string, std::string> string_dict(const std::map<std::string, std::string>& m) {
  c10::Dict<std::string, std::string> d;
  for (const auto& [k, v] : m) d.insert(k, v);
  return d;
}

c10::Dict<int64_t, double> recall_dict(const std::map<int64_t, double>& m) {
  c10::Dict<int64_t, double> d;
  for (const auto& [k, v] : m) d.insert(k, v);
  return d;
}

nlohmann::json recall_json(const std::map<int64_t, double>& m) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [n, r] : m) j[std::to_string(n)] = r;
  return j;
}

// Everything the attributes say, in one JSON text that metadata_sha256 covers.
std::string provenance_text(const ExportProvenance& p, int64_t seq_len) {
  const BuildInfo& b = build_info();
  nlohmann::json j;
  j["export"] = {{"exported_at", now_utc()},
                 {"seq_len", seq_len},
                 {"seqmatchnet", {{"version", b.version}, {"git_commit", b.git_commit}, {"git_tree", b.git_tree}}}};
  j["training_config"] = p.training_config;
  j["training_data"] = p.training_data;
  j["val_recall"] = recall_json(p.val_recall);
  j["test_recall"] = recall_json(p.test_recall);
  j["best_epoch"] = p.best_epoch;
  j["training"] = p.provenance_json.empty() ? nlohmann::json::object() : nlohmann::json::parse(p.provenance_json);
  return j.dump();
}

void register_string(torch::jit::Module& m, const char* name, const std::string& value) {
  m.register_attribute(name, c10::StringType::get(), value);
}

}  // namespace

void register_export_metadata(torch::jit::Module& module, const std::string& kind, int64_t seq_len, int64_t in_dim,
                              int64_t out_dim, const std::map<std::string, torch::Tensor>& parameters,
                              const ExportProvenance& provenance) {
  register_string(module, "kind", kind);
  module.register_attribute("seq_len", c10::IntType::get(), seq_len);
  module.register_attribute("in_dim", c10::IntType::get(), in_dim);
  module.register_attribute("out_dim", c10::IntType::get(), out_dim);
  register_string(module, "checksum", "");  // computed by finish_export with the module's own code
  std::map<std::string, std::string> digests;
  for (const auto& [name, t] : parameters) digests[name] = tensor_sha256(t);
  module.register_attribute("parameter_sha256", c10::DictType::create(c10::StringType::get(), c10::StringType::get()),
                            string_dict(digests));
  register_string(module, "seqmatchnet_version", build_info().version);
  register_string(module, "git_commit", build_info().git_commit);
  register_string(module, "training_config", provenance.training_config);
  module.register_attribute("training_data", c10::DictType::create(c10::StringType::get(), c10::StringType::get()),
                            string_dict(provenance.training_data));
  const auto recall_type = c10::DictType::create(c10::IntType::get(), c10::FloatType::get());
  module.register_attribute("val_recall", recall_type, recall_dict(provenance.val_recall));
  module.register_attribute("test_recall", recall_type, recall_dict(provenance.test_recall));
  module.register_attribute("best_epoch", c10::IntType::get(), provenance.best_epoch);
  const std::string text = provenance_text(provenance, seq_len);
  register_string(module, "provenance", text);
  register_string(module, "metadata_sha256", sha256_hex(text));
}

void finish_export(torch::jit::Module& module, const std::string& source, const std::string& path) {
  // One compilation unit: the module's methods and the checksum methods call each other.
  module.define(source + kChecksumSource);
  // The checksum by the very code verify() runs, so the two can never disagree on an intact file.
  module.setattr("checksum", module.run_method("compute_checksum"));
  module.eval();
  // Through a stream, as save_checkpoint does: LibTorch cannot fail a write without terminating.
  write_stream_atomically(path, [&](std::ostream& out) { module.save(out); });
}

void export_torchscript(SeqMatchTransform model, int64_t seq_len, const std::string& path,
                        const ExportProvenance& provenance) {
  model->to(torch::kCPU);
  torch::jit::Module module("SeqMatchNetTransform");
  const torch::Tensor weight = model->linear()->weight.detach().clone().contiguous();
  const torch::Tensor bias = model->linear()->bias.detach().clone().contiguous();
  module.register_parameter("weight", weight, /*is_buffer=*/false);
  module.register_parameter("bias", bias, /*is_buffer=*/false);
  register_export_metadata(module, "transform", seq_len, model->in_dim(), model->out_dim(),
                           {{"weight", weight}, {"bias", bias}}, provenance);
  const std::string source =
      std::string(kTransformSource) + kSequenceDistanceSource + kOnlineCommonSource + kOnlineFrameSource;
  finish_export(module, source, path);
}

namespace {

std::string string_attr(const torch::jit::Module& m, const char* name) {
  return m.hasattr(name) ? m.attr(name).toStringRef() : std::string();
}

std::map<std::string, std::string> string_map_attr(const torch::jit::Module& m, const char* name) {
  std::map<std::string, std::string> out;
  if (!m.hasattr(name)) return out;
  for (const auto& entry : m.attr(name).toGenericDict()) out[entry.key().toStringRef()] = entry.value().toStringRef();
  return out;
}

std::map<int64_t, double> recall_attr(const torch::jit::Module& m, const char* name) {
  std::map<int64_t, double> out;
  if (!m.hasattr(name)) return out;
  for (const auto& entry : m.attr(name).toGenericDict()) out[entry.key().toInt()] = entry.value().toDouble();
  return out;
}

ExportMetadata read_metadata(const torch::jit::Module& m) {
  ExportMetadata md;
  md.seq_len = m.attr("seq_len").toInt();
  md.in_dim = m.attr("in_dim").toInt();
  md.out_dim = m.hasattr("out_dim") ? m.attr("out_dim").toInt() : 0;
  md.checksum = string_attr(m, "checksum");
  md.seqmatchnet_version = string_attr(m, "seqmatchnet_version");
  md.git_commit = string_attr(m, "git_commit");
  md.provenance.training_config = string_attr(m, "training_config");
  md.provenance.training_data = string_map_attr(m, "training_data");
  md.provenance.val_recall = recall_attr(m, "val_recall");
  md.provenance.test_recall = recall_attr(m, "test_recall");
  md.provenance.best_epoch = m.hasattr("best_epoch") ? m.attr("best_epoch").toInt() : -1;
  md.provenance.provenance_json = string_attr(m, "provenance");
  return md;
}

// Checks every parameter against its SHA-256 (which names the damaged one), then the module's
// own verify(), then the provenance text. UserError naming the file and what differs.
void verify_export(const std::string& path, torch::jit::Module& m, ExportMetadata& md) {
  if (!m.hasattr("parameter_sha256") || !m.find_method("verify")) {
    spdlog::warn("{}: export without checksums (written before seqmatchnet had them): its weights cannot be verified",
                 path);
    return;
  }
  const std::map<std::string, std::string> expected = string_map_attr(m, "parameter_sha256");
  for (const auto& p : m.named_parameters(/*recurse=*/true)) {  // a SeqNet's are conv.weight, conv.bias
    const auto it = expected.find(p.name);
    if (it == expected.end()) throw UserError(path + ": damaged: parameter " + p.name + " has no checksum");
    if (tensor_sha256(p.value) != it->second) throw UserError(path + ": damaged: checksum mismatch in " + p.name);
  }
  if (!m.run_method("verify").toBool()) throw UserError(path + ": damaged: checksum mismatch (verify() is false)");
  if (sha256_hex(md.provenance.provenance_json) != string_attr(m, "metadata_sha256")) {
    throw UserError(path + ": damaged: checksum mismatch in provenance");
  }
  md.verified = true;
}

}  // namespace

struct TorchScriptTransform::Impl {
  mutable torch::jit::Module module;
  ExportMetadata metadata;
};

namespace {

// Loads a seqmatchnet export of any kind and verifies it: one-line UserError naming the file when
// it is missing, damaged, a training checkpoint, or not a seqmatchnet export.
torch::jit::Module load_verified_export(const std::string& path, ExportMetadata& metadata) {
  if (!std::filesystem::is_regular_file(path)) throw UserError(path + ": TorchScript model not found");
  // Before LibTorch parses anything: damaged TorchScript source or pickles can crash its parser.
  const std::vector<std::string> damaged_tensors = require_sound_zip(path, "a seqmatchnet TorchScript export");
  torch::jit::Module m;
  try {
    m = torch::jit::load(path, torch::kCPU);
  } catch (const std::exception& e) {  // c10::Error, and torch::jit::ErrorReport for damaged code/
    throw UserError(path + ": not a seqmatchnet TorchScript export, or damaged (LibTorch cannot read it: " +
                    first_error_line(e) + ")");
  }
  if (m.hasattr("seqmatchnet_checkpoint")) {
    throw UserError(path + ": a training checkpoint, not a TorchScript export (make one with `seqmatchnet export`, "
                           "or pass it as --checkpoint)");
  }
  if (!is_seqmatchnet_export(m)) {
    throw UserError(path + ": not a seqmatchnet TorchScript export (expected a file written by `seqmatchnet export`)");
  }
  try {
    metadata = read_metadata(m);
    verify_export(path, m, metadata);
    if (!metadata.verified && !damaged_tensors.empty()) {
      throw UserError(path + ": damaged: " + damaged_tensors.front() + " fails its CRC-32 check");
    }
  } catch (const UserError&) {
    throw;
  } catch (const std::exception& e) {
    throw UserError(path + ": damaged: " + first_error_line(e));
  }
  m.eval();
  return m;
}

// Exports written before `kind` existed are transforms; a kind this build does not know is
// a file of a newer seqmatchnet (or damage) and refused.
ModelKind export_kind(const std::string& path, const torch::jit::Module& m) {
  const std::string kind = string_attr(m, "kind");
  if (kind.empty()) return ModelKind::kTransform;
  const std::optional<ModelKind> parsed = parse_choice<ModelKind>(kind);
  if (!parsed) {
    throw UserError(path + ": an export of kind '" + kind + "', which this seqmatchnet does not know (" +
                    choice_list<ModelKind>() + "): written by a newer seqmatchnet, or damaged");
  }
  return *parsed;
}

}  // namespace

TorchScriptTransform::TorchScriptTransform(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->module = load_verified_export(path, impl_->metadata);
  if (!impl_->module.find_method("match")) {
    throw UserError(path + ": a " + choice_name(export_kind(path, impl_->module)) +
                    " export (one descriptor per window of frames), not a frame transform: this takes a transform "
                    "export (SeqMatchNet's); evaluate a sequence descriptor with `seqmatchnet eval --checkpoint`");
  }
}

bool is_seqmatchnet_export(const torch::jit::Module& m) {
  return m.hasattr("seq_len") && m.hasattr("in_dim") && (m.find_method("match") || m.hasattr("kind"));
}

ExportSummary inspect_export(const std::string& path) {
  ExportSummary s;
  const torch::jit::Module m = load_verified_export(path, s.metadata);
  s.kind = export_kind(path, m);
  s.kernel_size = m.hasattr("kernel_size") && s.kind == ModelKind::kSeqNet ? m.attr("kernel_size").toInt() : 0;
  return s;
}

TorchScriptTransform::~TorchScriptTransform() = default;
TorchScriptTransform::TorchScriptTransform(TorchScriptTransform&&) noexcept = default;

torch::Tensor TorchScriptTransform::embed(const torch::Tensor& descriptors) const {
  return map_row_chunks(descriptors, 8192,
                        [&](const torch::Tensor& rows) { return impl_->module.forward({rows}).toTensor(); });
}

torch::Tensor TorchScriptTransform::match(const torch::Tensor& reference, const torch::Tensor& query) const {
  const torch::NoGradGuard no_grad;
  return impl_->module.get_method("match")({reference, query}).toTensor();
}

int64_t TorchScriptTransform::seq_len() const { return impl_->metadata.seq_len; }
int64_t TorchScriptTransform::in_dim() const { return impl_->metadata.in_dim; }
const ExportMetadata& TorchScriptTransform::metadata() const { return impl_->metadata; }

}  // namespace seqmatchnet
