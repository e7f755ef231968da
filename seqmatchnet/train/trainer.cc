#include "seqmatchnet/train/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "seqmatchnet/common/error.h"
#include "seqmatchnet/common/progress.h"
#include "seqmatchnet/train/checkpoint.h"
#include "seqmatchnet/train/loss.h"
#include "seqmatchnet/train/mining.h"
#include "seqmatchnet/train/training_set.h"

namespace seqmatchnet {

nlohmann::json TrainReport::to_json() const {
  nlohmann::json j;
  j["history"] = history;
  j["best"] = {{"epoch", best_epoch}, {"val_recall_5", best_val_recall5}};
  if (val) j["val"] = val->to_json();
  if (test) j["test"] = test->to_json();
  nlohmann::json baseline = nlohmann::json::object();
  if (raw_single_test) baseline["single_frame"] = raw_single_test->to_json();
  if (raw_sequence_test) baseline["sequence"] = raw_sequence_test->to_json();
  j["raw_baseline"] = baseline;
  j["seconds_per_epoch"] = seconds_per_epoch;
  j["stopped_early"] = stopped_early;
  return j;
}

namespace {

std::unique_ptr<torch::optim::Optimizer> make_optimizer(const TrainOptions& o, SeqMatchTransform model) {
  if (o.optimizer == "adam") {
    return std::make_unique<torch::optim::Adam>(model->parameters(),
                                                torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay));
  }
  return std::make_unique<torch::optim::SGD>(
      model->parameters(), torch::optim::SGDOptions(o.lr).momentum(o.momentum).weight_decay(o.weight_decay));
}

void set_learning_rate(torch::optim::Optimizer& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) group.options().set_lr(lr);
}

std::string serialise_rng(const std::mt19937_64& rng) {
  std::ostringstream s;
  s << rng;
  return s.str();
}

void restore_rng(std::mt19937_64& rng, const std::string& state) {
  std::istringstream s(state);
  s >> rng;
}

// One pass over the training queries; returns the mean loss over optimiser steps.
struct EpochResult {
  double loss = 0;
  int64_t triplets = 0;
  int64_t skipped = 0;
};

EpochResult run_epoch(SeqMatchTransform model, torch::optim::Optimizer& optimizer, const TrainingSet& set,
                      NegativeMiner& miner, const TrainOptions& o, const torch::Device& device, std::mt19937_64& rng,
                      const std::string& label) {
  std::vector<int64_t> order(set.queries.size());
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  EpochResult result;
  double loss_sum = 0;
  int64_t steps = 0;
  Progress progress(label, static_cast<int64_t>(order.size()), "queries");
  for (size_t c0 = 0; c0 < order.size(); c0 += static_cast<size_t>(o.cache_refresh)) {
    const std::vector<int64_t> chunk(order.begin() + static_cast<std::ptrdiff_t>(c0),
                                     order.begin() + static_cast<std::ptrdiff_t>(std::min(order.size(), c0 + o.cache_refresh)));
    // The cache: the training frames through the current model, mining distances of the chunk.
    model->eval();
    MiningStats stats;
    const std::vector<Triplet> triplets = miner.mine(chunk, miner.refresh(model, chunk, device), rng, &stats);
    result.triplets += stats.mined;
    result.skipped += stats.skipped;
    model->train();
    int64_t reported = 0;
    for (size_t b0 = 0; b0 < triplets.size(); b0 += static_cast<size_t>(o.batch_size)) {
      const std::vector<Triplet> batch(triplets.begin() + static_cast<std::ptrdiff_t>(b0),
                                       triplets.begin() + static_cast<std::ptrdiff_t>(std::min(triplets.size(), b0 + o.batch_size)));
      optimizer.zero_grad();
      const torch::Tensor loss = batch_loss(model, set, batch, o.loss, o.hinge_margin(), device);
      loss.backward();
      optimizer.step();
      loss_sum += loss.item<double>();
      ++steps;
      // Progress counts queries of the chunk, mined or skipped, in proportion.
      const int64_t upto = static_cast<int64_t>(chunk.size() * std::min(triplets.size(), b0 + o.batch_size) / triplets.size());
      progress.advance(upto - reported, fmt::format("loss {:.4f}", loss_sum / static_cast<double>(steps)));
      reported = upto;
    }
    progress.advance(static_cast<int64_t>(chunk.size()) - reported);
  }
  result.loss = steps > 0 ? loss_sum / static_cast<double>(steps) : 0.0;
  progress.finish(fmt::format("loss {:.4f}", result.loss));
  return result;
}

}  // namespace

TrainReport train_model(const TrainerInputs& in) {
  const TrainOptions& o = in.train;
  const DataOptions& d = in.data_options;
  const SplitData train_split = *select_split(*in.data, d, "train", /*whole_if_unset=*/true, o.seq_len);
  const std::optional<SplitData> val_split = select_split(*in.data, d, "val", false, in.eval.seq_len);
  const std::optional<SplitData> test_split = select_split(*in.data, d, "test", false, in.eval.seq_len);

  const TrainingSet set = make_training_set(train_split.reference, train_split.query, o.seq_len, d.radius.train_positive,
                                            d.radius.train_negative);
  if (set.queries.empty()) {
    throw UserError("data.radius.train_positive: no training query has a reference frame within " +
                    fmt::format("{}", d.radius.train_positive) + " (check positions, units and data.splits.train)");
  }
  spdlog::info("training on {} of {} query frames ({} reference frames), L = {}, loss {}, mining {}", set.queries.size(),
               train_split.query.size(), train_split.reference.size(), o.seq_len, o.loss, o.mining);

  const std::string checkpoints = (std::filesystem::path(in.run_dir) / "checkpoints").string();
  std::filesystem::create_directories(checkpoints);
  const std::string last_path = checkpoints + "/last.pt", best_path = checkpoints + "/best.pt";

  std::mt19937_64 rng(in.seed);
  torch::manual_seed(in.seed);
  TrainReport report;
  CheckpointState state;
  SeqMatchTransform model{nullptr};
  if (in.resume) {
    LoadedCheckpoint loaded = load_checkpoint(last_path);
    model = loaded.model;
    state = loaded.state;
    require_input_dim(last_path, state.in_dim, "the data", train_split.reference.dim());
    restore_rng(rng, state.rng_state);
    report.history = nlohmann::json::parse(state.history_json);
    spdlog::info("resuming {} after epoch {}", in.run_dir, state.epoch);
  } else {
    model = make_transform(in.model, train_split.reference.dim());
    state.in_dim = model->in_dim();
    state.out_dim = model->out_dim();
    state.seq_len = o.seq_len;
    state.optimizer = o.optimizer;
  }
  if (!in.provenance_json.empty()) state.provenance_json = in.provenance_json;  // a resumed run records its resumption
  model->to(in.device);
  auto optimizer = make_optimizer(o, model);
  if (in.resume) load_optimizer_state(last_path, *optimizer);
  NegativeMiner miner(set, o);
  if (in.resume && state.negative_cache.defined()) miner.import_cache(state.negative_cache);

  double seconds = 0;
  int64_t epochs_run = 0;
  for (int64_t epoch = state.epoch + 1; epoch <= o.epochs; ++epoch) {
    const auto start = std::chrono::steady_clock::now();
    const double lr = o.lr * std::pow(o.lr_gamma, static_cast<double>((epoch - 1) / o.lr_step));
    set_learning_rate(*optimizer, lr);
    const EpochResult r = run_epoch(model, *optimizer, set, miner, o, in.device, rng,
                                    fmt::format("epoch {}/{}", epoch, o.epochs));
    nlohmann::json entry = {{"epoch", epoch}, {"loss", r.loss}, {"lr", lr}, {"triplets", r.triplets}, {"skipped", r.skipped}};
    double score = static_cast<double>(epoch);  // without val, the newest epoch is the best
    if (val_split) {
      model->eval();
      const RecallReport v = evaluate(model, *val_split, in.eval, d.radius.eval, in.device);
      entry["val"] = v.to_json()["recall"];
      score = v.at(5);
      spdlog::info("epoch {}: loss {:.4f}, val {}", epoch, r.loss, v.summary());
    } else {
      spdlog::info("epoch {}: loss {:.4f} ({} triplets, {} queries skipped)", epoch, r.loss, r.triplets, r.skipped);
    }
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    entry["seconds"] = elapsed;
    seconds += elapsed;
    ++epochs_run;
    report.history.push_back(entry);

    state.epoch = epoch;
    if (score > state.best_score) {
      state.best_score = score;
      state.best_epoch = epoch;
      state.stale_epochs = 0;
    } else {
      ++state.stale_epochs;
    }
    state.rng_state = serialise_rng(rng);
    state.history_json = report.history.dump();
    state.negative_cache = miner.export_cache();
    if (state.best_epoch == epoch) save_checkpoint(best_path, model, optimizer.get(), state);
    save_checkpoint(last_path, model, optimizer.get(), state);
    if (o.patience > 0 && state.stale_epochs >= o.patience) {
      spdlog::info("early stopping: no better val Recall@5 for {} epochs", o.patience);
      report.stopped_early = true;
      break;
    }
  }
  report.seconds_per_epoch = epochs_run > 0 ? seconds / static_cast<double>(epochs_run) : 0.0;

  SeqMatchTransform best = load_checkpoint(best_path).model;
  best->to(in.device);
  best->eval();
  report.best_epoch = state.best_epoch;
  report.best_val_recall5 = val_split ? state.best_score : -1.0;
  if (val_split) report.val = evaluate(best, *val_split, in.eval, d.radius.eval, in.device);
  const std::optional<SplitData>& final_split = test_split ? test_split : val_split;
  if (test_split) report.test = evaluate(best, *test_split, in.eval, d.radius.eval, in.device);
  if (final_split) {
    EvalOptions single = in.eval;
    single.seq_len = 1;
    report.raw_single_test = evaluate(nullptr, *final_split, single, d.radius.eval, in.device);
    report.raw_sequence_test = evaluate(nullptr, *final_split, in.eval, d.radius.eval, in.device);
  }
  return report;
}

std::string format_comparison_table(const TrainReport& report, const std::vector<int64_t>& columns) {
  const RecallReport* trained = report.test ? &*report.test : report.val ? &*report.val : nullptr;
  if (!trained || !report.raw_single_test || !report.raw_sequence_test) return "";
  std::ostringstream s;
  s << fmt::format("{:<32}", fmt::format("{} split, radius {}", trained->split, trained->radius));
  for (int64_t n : columns) s << fmt::format("  R@{:<4}", n);
  s << "\n";
  const auto row = [&](const std::string& name, const RecallReport& r) {
    s << fmt::format("{:<32}", name);
    for (int64_t n : columns) s << fmt::format("  {:<6.3f}", r.at(n));
    s << "\n";
  };
  row("raw, single frame (L=1)", *report.raw_single_test);
  row(fmt::format("raw, sequence matching (L={})", report.raw_sequence_test->seq_len), *report.raw_sequence_test);
  row(fmt::format("trained, sequence matching (L={})", trained->seq_len), *trained);
  return s.str();
}

TrainerInputs trainer_inputs(const ExperimentOptions& options, const Dataset& data, const torch::Device& device,
                             const std::string& run_dir, bool resume) {
  TrainerInputs in;
  in.data = &data;
  in.data_options = options.data;
  in.model = options.model;
  in.train = options.train;
  in.eval = options.eval;
  in.device = device;
  in.seed = static_cast<uint64_t>(options.seed);
  in.run_dir = run_dir;
  in.resume = resume;
  return in;
}

}  // namespace seqmatchnet
