#include "chiaro/core/fftw_lock.h"

namespace chiaro {

std::mutex& fftw_planner_mutex() {
  static std::mutex m;
  return m;
}

}  // namespace chiaro
