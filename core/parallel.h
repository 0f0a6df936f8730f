// Deterministic parallel loops: work item i always computes the same result
// whatever the thread count, because results are stored by index and no item
// reads another's state. The first exception (lowest index) is rethrown.
#pragma once

#include <cstddef>
#include <functional>

namespace softik {

// Number of threads to use for `requested` (0 = all cores).
int ResolveThreads(int requested);

// Calls fn(i) for i in [0, n) on up to `threads` threads (0 = all cores).
void ParallelFor(std::size_t n, int threads, const std::function<void(std::size_t)>& fn);

}  // namespace softik
