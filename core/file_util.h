// Whole-file reading and atomic writing: an output appears whole or not at all.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace softik {

// Opens `path` for reading, refusing anything but a regular file (a FIFO,
// a socket, a device or a directory) with an input Error naming it, so that a
// reader never blocks on a pipe nobody writes. Returns a descriptor (blocking,
// close-on-exec) the caller closes; throws an input Error "path: cannot open
// ..." when the file cannot be opened.
int OpenInputFile(const std::string& path);

// The file's bytes; throws an input Error as OpenInputFile does, or when it
// cannot be read.
std::string ReadFileOrThrow(const std::string& path);

// Reads a file in blocks, for files too large to hold whole.
class FileReader {
 public:
  explicit FileReader(const std::string& path);  // OpenInputFile
  ~FileReader();
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;
  // Up to `size` bytes into `buffer`; 0 at the end of the file. Throws an
  // input Error naming the file when reading fails.
  std::size_t Read(char* buffer, std::size_t size);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

// Checks an output file before any work is done: its directory must exist
// (else an input Error "OPTION: 'path': the directory 'dir' does not exist"),
// and it must not be any of `inputs` (pairs of option name and path), also
// when reached through another path, a symbolic or a hard link (same device
// and inode): an input Error naming both, so that no input is overwritten.
// Empty paths are skipped.
void CheckOutputFile(const std::string& option, const std::string& path,
                     const std::vector<std::pair<std::string, std::string>>& inputs);

// Writes `contents` to a temporary file beside `path`, flushes it, then
// renames it over `path`. Throws an input Error (exit 2) naming the path when
// its directory does not exist, a runtime Error (exit 1) if any other step
// fails, leaving `path` as it was.
void WriteFileAtomic(const std::string& path, std::string_view contents);

// Creates `dir` and its parents; throws a runtime Error on failure.
void MakeDirectories(const std::string& dir);

// SHA-256 of `bytes`, as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view bytes);
// SHA-256 of a file's contents, read in blocks; throws like ReadFileOrThrow.
std::string Sha256OfFile(const std::string& path);

}  // namespace softik
