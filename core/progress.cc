#include "core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace softik {

bool Progress::Enabled() { return ::isatty(STDERR_FILENO) == 1; }

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)), total_(total), enabled_(Enabled()),
      start_(std::chrono::steady_clock::now()), last_draw_(start_) {
  if (enabled_) Draw(0, false);
}

Progress::~Progress() {
  if (enabled_) Draw(done_.load(), true);
}

void Progress::Tick(std::size_t n) {
  const std::size_t done = done_ += n;
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  std::lock_guard<std::mutex> lock(mu_);
  if (done < total_ && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  Draw(done, false);
}

void Progress::Draw(std::size_t done, bool final) {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = total_ ? static_cast<double>(done) / static_cast<double>(total_) : 1.0;
  const int width = 30;
  const int filled = static_cast<int>(frac * width + 0.5);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(width, '.');
  const double left = done > 0 ? elapsed * (1.0 - frac) / frac : 0.0;
  std::fprintf(stderr, "\r%-12s [%s] %zu/%zu  %5.1fs elapsed, %5.1fs left%s", label_.c_str(),
               bar.c_str(), done, total_, elapsed, left, final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace softik
