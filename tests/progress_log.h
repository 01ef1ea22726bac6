// Test helper: what a Job's progress callback was told.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "chiaro/core/context.h"

namespace chiaro::test {

/// A Job's progress reports as they came: the fractions and the messages.
struct ProgressLog {
  std::vector<double> fractions;
  std::vector<std::string> messages;
  /// A Job (no cancel token) that records every report here (the log must outlive it).
  Job job() {
    Job j;
    j.progress = [this](double f, std::string_view m) {
      fractions.push_back(f);
      messages.emplace_back(m);
    };
    return j;
  }
};

}  // namespace chiaro::test
