#pragma once
// A retrieval shared among the workers of a distributed job: rank r of W answers a contiguous
// share of the M query frames, share_rows(M, r, W) (Retriever::retrieve_rows: the exhaustive
// matrix's columns of those queries, their shortlists and re-ranking, their descriptor or
// hierarchical searches), reading whatever frames their windows need from the whole query
// traversal every rank holds. The shares' top-k rows are then all-gathered in rank order, so
// every rank holds the whole [M, k] retrieval and computes the same Recall@N and precision-
// recall a single process would (rank 0 writes them). The shares are whole blocks of
// kQueryRowBlock (1024) rows, the blocks every retriever computes its products in
// (match/retrieval.h), so a share's rows are bit for bit the whole batch's: the same metrics.json.
//
// Only the [M, k] rankings travel (12 bytes per entry), never the [N, M] matrix: every metric
// (recall, confidence, precision-recall) is a function of each query's ranked list.

#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "seqmatchnet/distributed/communicator.h"
#include "seqmatchnet/match/retriever.h"

namespace seqmatchnet {

// The query frames rank `rank` of `size` answers of `m`: the share shard_of() gives it of the
// ceil(m / kQueryRowBlock) blocks of rows (the first ranks take one block more; a rank may take
// none when there are fewer blocks than ranks).
QueryRows share_rows(int64_t m, int64_t rank, int64_t size);

// retriever.retrieve(reference, query, k), computed in shares over `comm`'s ranks (all of it
// here when `comm` is null or a world of one). Every rank must call it with the same inputs.
// *parameters (when given) receives the retriever's parameters_used() for the whole batch
// (combine_share_parameters).
Retrieval retrieve_shared(Retriever& retriever, const EmbeddedTraversal& reference, const EmbeddedTraversal& query,
                          int64_t k, Communicator* comm, nlohmann::json* parameters = nullptr);

// The parameters_used() of the whole batch from those of its shares (`shares[r]` answered
// `rows[r]` query frames): per-query means ("candidates_per_query") weighted by the shares' rows
// (the shortlist's counts are whole numbers, so the mean is the one of one process, bit for
// bit); "seconds" the slowest share's (the wall time of the shared retrieval); every other key is
// the same on every share (options, k, the reference index each rank builds) and taken from the
// first.
nlohmann::json combine_share_parameters(const std::vector<nlohmann::json>& shares, const std::vector<int64_t>& rows);

}  // namespace seqmatchnet
