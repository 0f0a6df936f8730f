// A resumable collection (`softik collect ... --resume`): rows are appended to
// OUT.partial and flushed to the disk one by one as they are measured; a run
// that stops (Ctrl-C, a pulled cable, a power cut) is continued by running the
// same command again, which skips the rows already there, so no row is lost
// or measured twice. When the protocol completes, OUT is written whole
// (atomically, as WriteSamples does) and OUT.partial removed.
//
//   SampleJournal journal("samples.csv");
//   CollectGrid(rig, protocol, &journal);
//   journal.Finish();
#pragma once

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

  // Opens OUT.partial: an existing one must carry the same "protocol:"
  // comment (else an input Error), its complete rows are kept and a torn
  // last line dropped; a missing one is started with `comments`. Returns the
  // rows kept.
  std::size_t Begin(const std::vector<std::string>& comments) override;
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
};

}  // namespace softik
