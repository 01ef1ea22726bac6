// chiaro — a forward declaration of toml++'s table, for headers that take a parsed
// parameter file without including toml++ (see config.h for reading it).
#pragma once

namespace toml {
inline namespace v3 {
class table;
}
}  // namespace toml
