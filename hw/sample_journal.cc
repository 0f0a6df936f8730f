#include "hw/sample_journal.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string_view>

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

void WriteAll(int fd, const std::string& text, const std::string& path, bool sync) {
  const char* p = text.data();
  std::size_t left = text.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw RuntimeError(path + ": cannot append: " + std::strerror(errno));
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (sync && ::fdatasync(fd) != 0) {
    throw RuntimeError(path + ": cannot flush: " + std::strerror(errno));
  }
}


// The process holding a flock on the file (dev, ino), from /proc/locks;
// 0 when it cannot be told.
long LockHolder(const struct stat& st) {
  FILE* f = std::fopen("/proc/locks", "r");
  if (f == nullptr) return 0;
  char line[512];
  long holder = 0;
  while (std::fgets(line, sizeof line, f) != nullptr) {
    char kind[32] = {}, mode[32] = {}, access[32] = {};
    long pid = 0;
    unsigned maj = 0, min = 0;
    unsigned long ino = 0;
    // "1: FLOCK  ADVISORY  WRITE 4242 08:01:1234 0 EOF"
    if (std::sscanf(line, "%*d: %31s %31s %31s %ld %x:%x:%lu", kind, mode, access, &pid, &maj, &min,
                    &ino) == 7 &&
        std::strcmp(kind, "FLOCK") == 0 && maj == major(st.st_dev) && min == minor(st.st_dev) &&
        ino == st.st_ino) {
      holder = pid;
      break;
    }
  }
  std::fclose(f);
  return holder;
}

std::string ReadAll(int fd, const std::string& path) {
  std::string text;
  char buf[65536];
  off_t at = 0;
  while (true) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, at);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw RuntimeError(path + ": cannot read: " + std::strerror(errno));
    if (n == 0) return text;
    text.append(buf, static_cast<std::size_t>(n));
    at += n;
  }
}

// The journal's complete rows, or nothing when it holds no header yet (a run
// stopped before its first row). Throws an input Error naming file:line for
// a malformed row.
std::optional<CsvTable> ParseJournal(const std::string& path, std::string_view text) {
  bool has_header = false;
  for (std::size_t pos = 0; pos < text.size();) {
    std::size_t nl = text.find('\n', pos);
    if (nl == std::string_view::npos) nl = text.size();
    const std::string_view line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (!line.empty() && line[0] != '#') {
      has_header = true;
      break;
    }
  }
  if (!has_header) return std::nullopt;
  CsvTable table = CsvTable::Parse(path, text);
  if (table.header().size() != 11 || table.Find("t_s") < 0) {
    throw FileError(path, 0, 0, "--resume: not a journal of softik collect (header is not " +
                                    std::string(kHeader) + ")");
  }
  for (const CsvTable::Row& r : table.rows()) {
    for (std::size_t c = 0; c < table.header().size(); ++c) table.Number(r, static_cast<int>(c));
  }
  return table;
}

}  // namespace

SampleJournal::SampleJournal(std::string out_path)
    : out_path_(std::move(out_path)), journal_path_(out_path_ + ".partial") {}

SampleJournal::~SampleJournal() {
  if (fd_ >= 0) ::close(fd_);
}

std::size_t SampleJournal::Begin(const std::vector<std::string>& comments) {
  fd_ = ::open(journal_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NONBLOCK, 0644);
  if (fd_ < 0) {
    if (errno == ENOENT || errno == ENOTDIR) {
      throw InputError(journal_path_ + ": cannot create: its directory does not exist");
    }
    throw RuntimeError(journal_path_ + ": cannot open: " + std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw InputError(journal_path_ + ": --resume: not a regular file");
  }
  const int flags = ::fcntl(fd_, F_GETFL);
  if (flags >= 0) ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK);
  // One collection per journal: a second run would interleave its rows.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    if (err == EWOULDBLOCK) {
      const long holder = LockHolder(st);
      throw InputError(journal_path_ + ": --resume: another run " +
                       (holder > 0 ? "(process " + std::to_string(holder) + ") " : std::string()) +
                       "is collecting into it; wait for it to finish or stop it first");
    }
    throw RuntimeError(journal_path_ + ": cannot lock: " + std::strerror(err));
  }
  const std::string text = ReadAll(fd_, journal_path_);
  // Only whole lines count: a line torn by an interruption is cut off, and
  // so is a last line that does not hold a whole row.
  std::size_t keep = text.rfind('\n');
  keep = keep == std::string::npos ? 0 : keep + 1;
  std::optional<CsvTable> table;
  try {
    table = ParseJournal(journal_path_, std::string_view(text).substr(0, keep));
  } catch (const Error&) {
    const std::size_t prev = keep >= 2 ? text.rfind('\n', keep - 2) : std::string::npos;
    const std::size_t shorter = prev == std::string::npos ? 0 : prev + 1;
    // Still malformed: the journal is damaged within, not torn at its end.
    table = ParseJournal(journal_path_, std::string_view(text).substr(0, shorter));
    keep = shorter;
  }
  if (table.has_value()) {
    if (ProtocolLine(table->comments()) != ProtocolLine(comments)) {
      throw InputError(journal_path_ + ": --resume: collected with a different protocol ('" +
                       ProtocolLine(table->comments()) + "', now '" + ProtocolLine(comments) +
                       "'); delete it to start again");
    }
    const int ct = table->Require("t_s");
    for (const CsvTable::Row& r : table->rows()) t_offset_s_ = table->Number(r, ct);
    rows_kept_ = table->rows().size();
    if (::ftruncate(fd_, static_cast<off_t>(keep)) != 0 || ::lseek(fd_, 0, SEEK_END) < 0) {
      throw RuntimeError(journal_path_ + ": cannot reopen: " + std::strerror(errno));
    }
    return rows_kept_;
  }
  // New, or stopped before its header was whole: start it again.
  if (::ftruncate(fd_, 0) != 0 || ::lseek(fd_, 0, SEEK_SET) < 0) {
    throw RuntimeError(journal_path_ + ": cannot create: " + std::strerror(errno));
  }
  std::string head;
  for (const std::string& c : comments) head += "# " + c + "\n";
  head += std::string(kHeader) + "\n";
  WriteAll(fd_, head, journal_path_, true);
  last_sync_ = std::chrono::steady_clock::now();
  return 0;
}

void SampleJournal::ClockContinues() { t_offset_s_ = 0.0; }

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
  // Written at once (a killed process loses nothing written); flushed to
  // the disk at most kSyncInterval apart, so that a fast rig is not slowed
  // down to the disk's flush rate.
  const auto now = std::chrono::steady_clock::now();
  const bool sync = now - last_sync_ >= kSyncInterval;
  WriteAll(fd_, line, journal_path_, sync);
  if (sync) last_sync_ = now;
}

void SampleJournal::Finish() {
  if (fd_ >= 0 && ::fdatasync(fd_) != 0) {
    throw RuntimeError(journal_path_ + ": cannot flush: " + std::strerror(errno));
  }
  // The lock is held until the journal is gone.
  WriteSamples(out_path_, ReadSamples(journal_path_));
  std::filesystem::remove(journal_path_);
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
}

}  // namespace softik
