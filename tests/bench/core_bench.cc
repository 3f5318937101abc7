// Benchmarks of the foundation's hot paths: hashing artifacts for the cache (every cache lookup
// re-hashes every file of the artifact it trusts) and seeded random draws.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

#include "core/common/hash.h"
#include "core/common/rng.h"

namespace {

void BM_HashBytes(benchmark::State& state) {
  const std::vector<std::byte> data(static_cast<std::size_t>(state.range(0)), std::byte{7});
  for (auto _ : state) benchmark::DoNotOptimize(swan::HashBytes(data));
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations()) * state.range(0));
}
// 2.7 MB = one 1280x720 RGB frame.
BENCHMARK(BM_HashBytes)->Arg(4096)->Arg(1280 * 720 * 3);

void BM_RngNormal(benchmark::State& state) {
  swan::Rng rng(1);
  for (auto _ : state) benchmark::DoNotOptimize(rng.Normal());
}
BENCHMARK(BM_RngNormal);

}  // namespace
