#include "core/error.h"

namespace softik {

Error FileError(const std::string& path, int line, int col, const std::string& message) {
  std::string where = path;
  if (line > 0) {
    where.append(":").append(std::to_string(line));
    if (col > 0) where.append(":").append(std::to_string(col));
  }
  where.append(": ").append(message);
  return Error(ErrorKind::kInput, where);
}

}  // namespace softik
