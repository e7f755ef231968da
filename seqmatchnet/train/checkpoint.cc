#include "seqmatchnet/train/checkpoint.h"

#include <filesystem>

#include "seqmatchnet/common/atomic_file.h"
#include "seqmatchnet/common/error.h"

namespace seqmatchnet {

namespace {

constexpr int64_t kFormatVersion = 1;

torch::Tensor string_tensor(const std::string& s) {
  torch::Tensor t = torch::empty({static_cast<int64_t>(s.size())}, torch::kUInt8);
  std::memcpy(t.data_ptr<uint8_t>(), s.data(), s.size());
  return t;
}

std::string tensor_string(const torch::Tensor& t) {
  const torch::Tensor c = t.contiguous();
  return std::string(reinterpret_cast<const char*>(c.data_ptr<uint8_t>()), static_cast<size_t>(c.numel()));
}

torch::Tensor read(torch::serialize::InputArchive& archive, const char* key) {
  torch::Tensor t;
  archive.read(key, t);
  return t;
}

}  // namespace

void save_checkpoint(const std::string& path, SeqMatchTransform model, torch::optim::Optimizer* optimizer,
                     const CheckpointState& state) {
  torch::serialize::OutputArchive archive;
  archive.write("seqmatchnet_checkpoint", torch::tensor(kFormatVersion));
  torch::serialize::OutputArchive model_archive;
  model->save(model_archive);
  archive.write("model", model_archive);
  if (optimizer) {
    torch::serialize::OutputArchive optimizer_archive;
    optimizer->save(optimizer_archive);
    archive.write("optimizer", optimizer_archive);
  }
  const torch::Tensor dims = torch::tensor({state.in_dim, state.out_dim, state.seq_len, state.epoch, state.best_epoch,
                                            state.stale_epochs});
  archive.write("dims", dims);
  archive.write("best_score", torch::tensor(state.best_score, torch::kFloat64));
  archive.write("rng_state", string_tensor(state.rng_state));
  archive.write("history_json", string_tensor(state.history_json));
  archive.write("optimizer_name", string_tensor(state.optimizer));
  archive.write("negative_cache", state.negative_cache.defined() ? state.negative_cache : torch::empty({0}, torch::kInt64));
  if (state.mid_epoch()) {
    archive.write("epoch_order", state.epoch_order);
    archive.write("chunk_triplets", state.chunk_triplets.defined() ? state.chunk_triplets : torch::empty({0}, torch::kInt64));
    archive.write("epoch_position_json", string_tensor(state.epoch_position_json));
  }
  // Through a stream that never fails towards LibTorch: on a failed write its serialiser throws
  // again from a destructor while unwinding, which ends the process (atomic_file.h).
  write_stream_atomically(path, [&](std::ostream& out) { archive.save_to(out); });
}

LoadedCheckpoint load_checkpoint(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw UserError(path + ": checkpoint not found");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    read(archive, "seqmatchnet_checkpoint");
    const torch::Tensor dims = read(archive, "dims");
    LoadedCheckpoint out;
    CheckpointState& s = out.state;
    s.in_dim = dims[0].item<int64_t>();
    s.out_dim = dims[1].item<int64_t>();
    s.seq_len = dims[2].item<int64_t>();
    s.epoch = dims[3].item<int64_t>();
    s.best_epoch = dims[4].item<int64_t>();
    s.stale_epochs = dims[5].item<int64_t>();
    s.best_score = read(archive, "best_score").item<double>();
    s.rng_state = tensor_string(read(archive, "rng_state"));
    s.history_json = tensor_string(read(archive, "history_json"));
    s.optimizer = tensor_string(read(archive, "optimizer_name"));
    s.negative_cache = read(archive, "negative_cache");
    torch::Tensor position;
    if (archive.try_read("epoch_position_json", position)) {
      s.epoch_position_json = tensor_string(position);
      s.epoch_order = read(archive, "epoch_order");
      s.chunk_triplets = read(archive, "chunk_triplets");
    }
    out.model = SeqMatchTransform(s.in_dim, s.out_dim);
    torch::serialize::InputArchive model_archive;
    archive.read("model", model_archive);
    out.model->load(model_archive);
    return out;
  } catch (const c10::Error& e) {
    throw UserError(path + ": not a seqmatchnet checkpoint (expected a file written by `seqmatchnet train`)");
  }
}

LoadedCheckpoint load_model(const std::string& path, const torch::Device& device) {
  LoadedCheckpoint loaded = load_checkpoint(path);
  loaded.model->to(device);
  loaded.model->eval();
  return loaded;
}

void load_optimizer_state(const std::string& path, torch::optim::Optimizer& optimizer) {
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path);
    torch::serialize::InputArchive optimizer_archive;
    archive.read("optimizer", optimizer_archive);
    optimizer.load(optimizer_archive);
  } catch (const c10::Error& e) {
    throw UserError(path + ": checkpoint holds no usable optimiser state (cannot resume from it)");
  }
}

}  // namespace seqmatchnet
