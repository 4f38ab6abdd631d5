#pragma once
// The colour reference the simulator paints and colour calibration fits to.

#include <array>

namespace ergbd::colour {

/// The 24 patches of an X-Rite ColorChecker Classic as 8-bit sRGB (R, G, B), row by row from dark skin to black
/// (X-Rite's values for charts made after November 2014).
const std::array<std::array<int, 3>, 24>& colorchecker_srgb();

}  // namespace ergbd::colour
