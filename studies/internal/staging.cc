#include "studies/internal/staging.h"

#include <stdlib.h>

#include <algorithm>

#include "core/error.h"
#include "core/file_util.h"

namespace softik::paper_study {

namespace fs = std::filesystem;

Staging::Staging(const std::string& out_dir, const std::vector<std::string>& subdirs) : out_dir_(out_dir) {
  // The directories MakeDirectories is about to create, deepest first.
  std::error_code ec;
  for (fs::path p = fs::path(out_dir_); !p.empty() && !fs::exists(p, ec); p = p.parent_path()) {
    created_.push_back(p);
    if (p == p.parent_path()) break;
  }
  try {
    MakeDirectories(out_dir_);
    std::string pattern = (fs::path(out_dir_) / ".partial-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw RuntimeError("cannot create a work directory in " + out_dir_);
    }
    path_ = pattern;
    for (const std::string& sub : subdirs) MakeDirectories(path_ + "/" + sub);
  } catch (...) {
    Discard();
    throw;
  }
}

Staging::~Staging() { Discard(); }

void Staging::Commit(const std::vector<std::string>& last) {
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(path_)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  std::stable_partition(entries.begin(), entries.end(), [&](const fs::path& p) {
    return std::find(last.begin(), last.end(), p.filename().string()) == last.end();
  });
  for (const fs::path& from : entries) {
    const fs::path to = fs::path(out_dir_) / from.filename();
    std::error_code ec;
    if (fs::is_directory(to, ec)) fs::remove_all(to, ec);
    fs::rename(from, to, ec);
    if (ec)
      throw RuntimeError("cannot move " + from.string() + " to " + to.string() + ": " +
                         ec.message());
  }
  created_.clear();  // DIR now holds the study: keep it
}

void Staging::Discard() noexcept {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
  for (const fs::path& p : created_) fs::remove(p, ec);
}

}  // namespace softik::paper_study
