// chiaro — third-party messages in chiaro's words.
#pragma once

#include <string>

namespace chiaro {

/// A library's message on one line: trailing newlines dropped, inner ones turned into "; ".
std::string one_line(std::string message);

}  // namespace chiaro
