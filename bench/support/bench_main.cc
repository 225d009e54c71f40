// The main() of the benchmarks that measure the engine as the server and
// the CLIs run it: the allocator tuned first, as they do
// (engine/common/allocator_tuning.h; CIRCUMPLEX_DEFAULT_MALLOC=1 measures
// glibc's defaults instead), then Google Benchmark's usual main. Linked by
// the benchmarks bench/CMakeLists.txt lists (they define no main of their
// own); the others use BENCHMARK_MAIN().
#include <benchmark/benchmark.h>

#include "engine/common/allocator_tuning.h"

int main(int argc, char** argv) {
  circumplex::TuneAllocatorForEngine();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
