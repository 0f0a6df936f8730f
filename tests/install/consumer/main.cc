#include <cstdio>

#include "core/metrics.h"
#include "core/version.h"

int main() {
  const auto m = softik::ComputePositionMetrics({3, 4, 5}, 210.0);
  std::printf("softik %s mean %.1f\n", softik::kVersion, m.mean_mm);
  return m.mean_mm == 4.0 ? 0 : 1;
}
