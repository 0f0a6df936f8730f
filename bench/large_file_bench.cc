// Reading large samples files (core/dataset.h): ReadSamples streams the file
// row by row, so the memory it takes is what it keeps, the rows. Reported per
// row: the heap held by the SampleFile once read (glibc's mallinfo2 before
// and after) and the reading time. A bad line near the start of a large file
// is reported without reading the rest. Target (issue 17): a few hundred
// bytes per row (at most 300), whatever the file's size.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/dataset.h"
#include "core/error.h"

namespace softik {
namespace {

namespace fs = std::filesystem;

// A samples file of `rows` rows (the grid collection's columns), written once.
std::string SamplesFile(long rows, bool bad_line_3) {
  const std::string path = (fs::temp_directory_path() /
                            ("softik_large_" + std::to_string(rows) + (bad_line_3 ? "_bad" : "") +
                             "_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  if (fs::exists(path)) return path;
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fputs("# softik samples\np1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep,m1_kpa,m2_kpa,m3_kpa,t_s\n",
             f);
  for (long i = 0; i < rows; ++i) {
    const double p1 = (i % 6) * 40, p2 = (i / 6 % 6) * 40, p3 = (i / 36 % 6) * 40;
    if (bad_line_3 && i == 0) {
      std::fputs("20,20,20,0,0,oops,1,20,20,20,1\n", f);
      continue;
    }
    std::fprintf(f, "%g,%g,%g,%.4f,%.4f,%.4f,%ld,%.3f,%.3f,%.3f,%.2f\n", p1, p2, p3,
                 0.01 * (i % 997), -0.02 * (i % 991), 210 + 0.001 * (i % 983), i / 216 + 1,
                 p1 + 0.1, p2 - 0.1, p3 + 0.05, 0.5 * i);
  }
  std::fclose(f);
  return path;
}

// Bytes in use on the heap: small blocks (uordblks) and the mmap'd large
// ones (hblkhd), where a vector of millions of rows lives.
std::size_t HeapInUse() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

void BM_ReadSamples(benchmark::State& state) {
  const long rows = state.range(0);
  const std::string path = SamplesFile(rows, false);
  double bytes_per_row = 0;
  for (auto _ : state) {
    const std::size_t before = HeapInUse();
    SampleFile f = ReadSamples(path);
    const std::size_t after = HeapInUse();
    bytes_per_row = static_cast<double>(after - before) / static_cast<double>(f.rows.size());
    benchmark::DoNotOptimize(f.rows.data());
  }
  state.counters["heap_bytes_per_row"] = bytes_per_row;
  state.counters["file_bytes_per_row"] = static_cast<double>(fs::file_size(path)) / rows;
  state.counters["rows_per_s"] = benchmark::Counter(static_cast<double>(rows) * state.iterations(),
                                                    benchmark::Counter::kIsRate);
  fs::remove(path);
}
BENCHMARK(BM_ReadSamples)->Arg(100000)->Arg(2000000)->Unit(benchmark::kMillisecond)->Iterations(2);

// Line 3 of a 2-million-row file is bad: the error comes at once.
void BM_BadLine3OfALargeFile(benchmark::State& state) {
  const std::string path = SamplesFile(2000000, true);
  for (auto _ : state) {
    try {
      benchmark::DoNotOptimize(ReadSamples(path).rows.data());
      state.SkipWithError("the bad line 3 was not reported");
    } catch (const Error&) {
    }
  }
  fs::remove(path);
}
BENCHMARK(BM_BadLine3OfALargeFile)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace softik

BENCHMARK_MAIN();
