// Independent jobs on a pool of threads (the harness's runs, the trade study's points): f(i) for
// i = 0 … n−1, at most `jobs` at a time, each index once; returns when all are done. f must not
// throw (record the error in its own result).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace granval::validation {

template <class F>
void parallel_for(std::size_t n, int jobs, F&& f) {
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    for (std::size_t i; (i = next++) < n;) f(i);
  };
  const int threads = std::max(1, std::min(jobs, static_cast<int>(n)));
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
}

}  // namespace granval::validation
