#include "chiaro/core/error.h"

namespace chiaro {

void check_failed(const char* file, int line, const std::string& what) {
  throw InternalError("internal error: " + std::string(file) + ":" + std::to_string(line) + ": " + what);
}

std::string to_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace chiaro
