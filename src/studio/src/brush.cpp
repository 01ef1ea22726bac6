#include "chiaro/studio/studio.h"

namespace chiaro::studio {
void paint_stroke(Image&, const std::vector<std::array<double, 2>>&, double, double, float) {}
}  // namespace chiaro::studio
