// A progress bar on stderr with counts and time left, shown only when stderr
// is a terminal (CLI.md: quiet otherwise). Thread-safe.
//
//   Progress bar("training", n);
//   ... bar.Tick(); ...
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace softik {

class Progress {
 public:
  Progress(std::string label, std::size_t total);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Tick(std::size_t n = 1);
  // Whether bars are drawn in this process (stderr is a terminal).
  static bool Enabled();

 private:
  void Draw(std::size_t done, bool final);
  std::string label_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  bool enabled_;
  std::mutex mu_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace softik
