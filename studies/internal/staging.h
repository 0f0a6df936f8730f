// A study's work directory (private to studies/, not installed):
// DIR/.partial-XXXXXX, with its subdirectories (the paper study's: data/,
// models/, runs/, eval/, sweeps/ and figures/) made, moved into DIR by Commit(). If the study fails first it is
// removed, and so are DIR and any of its parents that this class created (a
// DIR that existed before is left as it was).
//
//   Staging staging(out_dir);
//   WriteFileAtomic(staging.path() + "/report.md", text);
//   staging.Commit({"report.md"});  // moved last
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace softik::paper_study {

class Staging {
 public:
  // `subdirs` are made in the work directory (the paper study's by default).
  explicit Staging(const std::string& out_dir,
                   const std::vector<std::string>& subdirs = {"data", "models", "runs", "eval", "sweeps",
                                                              "figures"});
  ~Staging();
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;

  const std::string& path() const { return path_; }

  // Moves every entry into DIR, replacing what is there (each entry is whole
  // at all times: a rename). The entries named in `last` go last, so a report
  // never points at figures that are not there yet.
  void Commit(const std::vector<std::string>& last);

 private:
  // Removes the work directory, then each directory in created_ that is
  // empty (fs::remove leaves a non-empty one alone).
  void Discard() noexcept;

  std::string out_dir_;
  std::string path_;
  std::vector<std::filesystem::path> created_;  // deepest first
};

}  // namespace softik::paper_study
