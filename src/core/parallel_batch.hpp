// The batch calls' thread policy (set_batch_threads), shared by Codec and
// VectorCodec: small batches, or set_batch_threads(1), on the caller's
// thread; larger ones in fixed chunks on several threads. Fixed chunks, so
// that merging the chunks' reports in order gives exactly one thread's.
#pragma once

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/codec_core.hpp"

namespace normpack {

constexpr std::size_t kBatchChunk = std::size_t{1} << 15;

// Runs body(begin, end, report) over [0, count) and returns the chunks'
// reports in order (one report for a batch run on the caller's thread).
template <class Report, class Body>
std::vector<Report> run_batch_chunks(std::size_t count, Body body) {
  const unsigned threads = batch_threads();
  if (count < kParallelBatch || threads == 1) {
    std::vector<Report> one(1);
    body(std::size_t{0}, count, one[0]);
    return one;
  }
  const std::size_t chunks = (count + kBatchChunk - 1) / kBatchChunk;
  std::vector<Report> reports(chunks);
  const auto run = [&] {
    tbb::parallel_for(std::size_t{0}, chunks, [&](std::size_t c) {
      const std::size_t b = c * kBatchChunk, e = std::min(count, b + kBatchChunk);
      body(b, e, reports[c]);
    });
  };
  if (threads == 0) {
    run();
  } else {
    // "At most": TBB itself takes at most 2^16, and no machine has the cores.
    tbb::task_arena arena(static_cast<int>(std::min(threads, 4096u)));
    arena.execute(run);
  }
  return reports;
}

// Index of chunk c's first item in a batch that run_batch_chunks split.
inline std::size_t batch_chunk_begin(std::size_t c) { return c * kBatchChunk; }

// run_batch_chunks for a report of invalid items (invalid_count,
// first_invalid): the chunks' reports merged in order, identical to one
// thread's.
template <class Report, class Body>
Report run_batch(std::size_t count, Body body) {
  const std::vector<Report> reports = run_batch_chunks<Report>(count, body);
  Report report;
  for (std::size_t c = 0; c < reports.size(); ++c) {
    if (reports[c].invalid_count == 0) continue;
    if (report.invalid_count == 0) report.first_invalid = batch_chunk_begin(c) + reports[c].first_invalid;
    report.invalid_count += reports[c].invalid_count;
  }
  return report;
}

}  // namespace normpack
