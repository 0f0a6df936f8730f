// A resumable collection (`softik collect ... --resume`): rows are appended to
// OUT.partial one by one as they are measured (a killed run loses none of
// them) and flushed to the disk at least every 0.25 s (a power cut loses at
// most the rows of the last 0.25 s; a real rig takes seconds per row); a run
// that stops (Ctrl-C, a pulled cable, a power cut) is continued by running the
// same command again, which skips the rows already there, so no row is lost
// or measured twice. When the protocol completes, OUT is written whole
// (atomically, as WriteSamples does) and OUT.partial removed.
//
//   SampleJournal journal("samples.csv");
//   CollectGrid(rig, protocol, &journal);
//   journal.Finish();
#pragma once

#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "core/dataset.h"
#include "hw/collect.h"

namespace softik {

class SampleJournal : public CollectSink {
 public:
  // Nothing is opened until Begin.
  explicit SampleJournal(std::string out_path);
  ~SampleJournal() override;
  SampleJournal(const SampleJournal&) = delete;
  SampleJournal& operator=(const SampleJournal&) = delete;

  // Opens and locks OUT.partial (flock, held until Finish or destruction):
  // when another run holds it, an input Error naming that process. An
  // existing journal must carry the same "protocol:" comment (else an input
  // Error); its complete rows are kept, and a torn last line (a kill in the
  // middle of a write) is cut back to the last whole row; one stopped before
  // its header was whole, or a missing one, is started with `comments`.
  // Returns the rows kept.
  std::size_t Begin(const std::vector<std::string>& comments) override;
  // The rig replayed the kept rows, so its clock already counts them: t_s of
  // new rows is taken as it comes.
  void ClockContinues() override;
  // Appends the row (its t_s continued from the earlier runs' last) and
  // flushes it to the disk; throws a runtime Error if it cannot.
  void Row(const SampleRow& row) override;
  // Writes OUT from the journal atomically and removes the journal.
  void Finish();

  const std::string& journal_path() const { return journal_path_; }
  std::size_t rows_kept() const { return rows_kept_; }

 private:
  std::string out_path_;
  std::string journal_path_;
  int fd_ = -1;
  std::size_t rows_kept_ = 0;
  double t_offset_s_ = 0.0;
  static constexpr std::chrono::milliseconds kSyncInterval{250};
  std::chrono::steady_clock::time_point last_sync_;
};

}  // namespace softik
