#include "chiaro/core/error.h"

#include <cstdio>
#include <cstdlib>

namespace chiaro {

void check_failed(const char* file, int line, const std::string& what) {
  std::fprintf(stderr, "internal error: %s:%d: %s\n", file, line, what.c_str());
  std::abort();
}

std::string to_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace chiaro
