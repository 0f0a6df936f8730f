// Whole-file reading and atomic writing: an output appears whole or not at all.
#pragma once

#include <string>
#include <string_view>

namespace softik {

// The file's bytes; throws an input Error "path: cannot open ..." otherwise.
std::string ReadFileOrThrow(const std::string& path);

// Writes `contents` to a temporary file beside `path`, flushes it, then
// renames it over `path`. Throws a runtime Error (exit 1) if any step fails,
// leaving `path` as it was.
void WriteFileAtomic(const std::string& path, std::string_view contents);

// Creates `dir` and its parents; throws a runtime Error on failure.
void MakeDirectories(const std::string& dir);

// SHA-256 of `bytes`, as 64 lowercase hex digits.
std::string Sha256Hex(std::string_view bytes);
// SHA-256 of a file's contents; throws like ReadFileOrThrow.
std::string Sha256OfFile(const std::string& path);

}  // namespace softik
