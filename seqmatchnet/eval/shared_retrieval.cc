#include "seqmatchnet/eval/shared_retrieval.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "seqmatchnet/distributed/shard.h"

namespace seqmatchnet {

namespace {

// Every rank's `mine`, in rank order, on every rank.
std::vector<nlohmann::json> all_gather_json(Communicator& comm, const nlohmann::json& mine) {
  const std::string text = mine.dump();
  const auto length = static_cast<int64_t>(text.size());
  const torch::Tensor bytes = torch::from_blob(const_cast<char*>(text.data()), {length}, torch::kUInt8).clone();
  const torch::Tensor lengths = comm.all_gather_rows(torch::tensor({length}, torch::kInt64));
  const torch::Tensor all = comm.all_gather_rows(bytes).contiguous();
  std::vector<nlohmann::json> out;
  const auto* data = reinterpret_cast<const char*>(all.data_ptr<uint8_t>());
  int64_t at = 0;
  for (int64_t r = 0; r < lengths.size(0); ++r) {
    const int64_t n = lengths[r].item<int64_t>();
    out.push_back(nlohmann::json::parse(std::string(data + at, data + at + n)));
    at += n;
  }
  return out;
}

}  // namespace

QueryRows share_rows(int64_t m, int64_t rank, int64_t size) {
  const int64_t blocks = (m + kQueryRowBlock - 1) / kQueryRowBlock;
  const Shard s = shard_of(static_cast<size_t>(blocks), rank, size);
  return {std::min(m, static_cast<int64_t>(s.begin) * kQueryRowBlock),
          std::min(m, static_cast<int64_t>(s.end) * kQueryRowBlock)};
}

nlohmann::json combine_share_parameters(const std::vector<nlohmann::json>& shares, const std::vector<int64_t>& rows) {
  if (shares.empty()) return nullptr;
  nlohmann::json out = shares.front();
  if (!out.is_object()) return out;
  int64_t total = 0;
  for (int64_t r : rows) total += r;
  if (out.contains("candidates_per_query")) {
    // The shares that answered any query: when they all say the same, so does the whole batch
    // (the descriptor retriever's constant k keeps its type); otherwise the count of candidates
    // each share re-ranked (a whole number) summed and divided once, as one process divides.
    bool same = true;
    int64_t candidates = 0;
    const nlohmann::json* first = nullptr;
    for (size_t s = 0; s < shares.size(); ++s) {
      if (rows[s] == 0) continue;
      const nlohmann::json& v = shares[s].at("candidates_per_query");
      if (first == nullptr) first = &v;
      same = same && v == *first;
      candidates += std::llround(v.get<double>() * static_cast<double>(rows[s]));
    }
    if (first != nullptr) {
      out["candidates_per_query"] =
          same ? *first : nlohmann::json(static_cast<double>(candidates) / static_cast<double>(total));
    }
  }
  if (out.contains("seconds")) {
    double slowest = 0;
    for (const nlohmann::json& s : shares) slowest = std::max(slowest, s.value("seconds", 0.0));
    out["seconds"] = slowest;
  }
  return out;
}

Retrieval retrieve_shared(Retriever& retriever, const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                          int64_t k, Communicator* comm, nlohmann::json* parameters) {
  if (comm == nullptr || comm->size() == 1) {
    Retrieval top = retriever.retrieve(reference, query, k);
    if (parameters) *parameters = retriever.parameters_used();
    return top;
  }
  const int64_t m = query.frames.size(0);
  const Retrieval mine = retriever.retrieve_rows(reference, query, k, share_rows(m, comm->rank(), comm->size()));
  // The shares end at different times (load, uneven rows): meet without a deadline first.
  comm->wait_for_all("the evaluation's retrieval");
  Retrieval top{comm->all_gather_rows(mine.indices.to(torch::kCPU).contiguous()),
                comm->all_gather_rows(mine.distances.to(torch::kCPU).contiguous())};
  const std::vector<nlohmann::json> shares = all_gather_json(*comm, retriever.parameters_used());
  if (parameters) {
    std::vector<int64_t> rows;
    for (int64_t r = 0; r < comm->size(); ++r) rows.push_back(share_rows(m, r, comm->size()).size());
    *parameters = combine_share_parameters(shares, rows);
  }
  return top;
}

}  // namespace seqmatchnet
