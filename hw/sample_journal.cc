#include "hw/sample_journal.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/csv.h"
#include "core/error.h"
#include "core/file_util.h"

namespace softik {
namespace {

const char* const kHeader = "p1_kpa,p2_kpa,p3_kpa,x_mm,y_mm,z_mm,rep,m1_kpa,m2_kpa,m3_kpa,t_s";

std::string ProtocolLine(const std::vector<std::string>& comments) {
  for (const std::string& c : comments) {
    if (c.rfind("protocol:", 0) == 0) return c;
  }
  return "";
}

void WriteAll(int fd, const std::string& text, const std::string& path) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw RuntimeError(path + ": cannot append: " + std::strerror(errno));
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fdatasync(fd) != 0) throw RuntimeError(path + ": cannot flush: " + std::strerror(errno));
}

}  // namespace

SampleJournal::SampleJournal(std::string out_path)
    : out_path_(std::move(out_path)), journal_path_(out_path_ + ".partial") {}

SampleJournal::~SampleJournal() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t SampleJournal::Begin(const std::vector<std::string>& comments) {
  std::error_code ec;
  if (std::filesystem::exists(journal_path_, ec)) {
    std::string text = ReadFileOrThrow(journal_path_);
    // A row torn by an interruption is dropped (it was never complete).
    const std::size_t last_nl = text.rfind('\n');
    text.resize(last_nl == std::string::npos ? 0 : last_nl + 1);
    const CsvTable table = CsvTable::Parse(journal_path_, text);
    if (ProtocolLine(table.comments()) != ProtocolLine(comments)) {
      throw InputError(journal_path_ + ": --resume: collected with a different protocol ('" +
                       ProtocolLine(table.comments()) + "', now '" + ProtocolLine(comments) +
                       "'); delete it to start again");
    }
    const int ct = table.Require("t_s");
    for (const CsvTable::Row& r : table.rows()) {
      for (std::size_t c = 0; c < table.header().size(); ++c) table.Number(r, static_cast<int>(c));
      t_offset_s_ = table.Number(r, ct);
    }
    rows_kept_ = table.rows().size();
    fd_ = ::open(journal_path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0 || ::ftruncate(fd_, static_cast<off_t>(text.size())) != 0 ||
        ::lseek(fd_, 0, SEEK_END) < 0) {
      throw RuntimeError(journal_path_ + ": cannot reopen: " + std::strerror(errno));
    }
    return rows_kept_;
  }
  fd_ = ::open(journal_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RuntimeError(journal_path_ + ": cannot create: " + std::strerror(errno));
  std::string head;
  for (const std::string& c : comments) head += "# " + c + "\n";
  head += std::string(kHeader) + "\n";
  WriteAll(fd_, head, journal_path_);
  return 0;
}

void SampleJournal::Row(const SampleRow& row) {
  if (fd_ < 0) throw RuntimeError(journal_path_ + ": not open");
  const Vec3 m = row.measured_kpa.value_or(Vec3::Constant(std::nan("")));
  std::string line;
  for (double v : {row.pressures_kpa[0], row.pressures_kpa[1], row.pressures_kpa[2], row.tip_mm[0],
                   row.tip_mm[1], row.tip_mm[2]}) {
    line += FormatDouble(v) + ",";
  }
  line += std::to_string(row.rep.value_or(0)) + ",";
  for (int i = 0; i < 3; ++i) line += FormatDouble(m[i]) + ",";
  line += FormatDouble(t_offset_s_ + row.t_s.value_or(0.0)) + "\n";
  WriteAll(fd_, line, journal_path_);
}

void SampleJournal::Finish() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  WriteSamples(out_path_, ReadSamples(journal_path_));
  std::filesystem::remove(journal_path_);
}

}  // namespace softik
