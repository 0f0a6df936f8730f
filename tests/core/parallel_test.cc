#include "core/parallel.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace softik {
namespace {

TEST(ParallelFor, SameResultsForAnyThreadCount) {
  for (int threads : {1, 2, 4}) {
    std::vector<double> out(1000);
    ParallelFor(out.size(), threads, [&](std::size_t i) { out[i] = static_cast<double>(i * i); });
    for (std::size_t i = 0; i < out.size(); ++i) ASSERT_EQ(out[i], static_cast<double>(i * i));
  }
}

TEST(ParallelFor, RethrowsTheLowestIndexFailure) {
  try {
    ParallelFor(100, 2, [](std::size_t i) {
      if (i == 17 || i == 60) throw std::runtime_error(std::to_string(i));
    });
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "17");
  }
}

}  // namespace
}  // namespace softik
