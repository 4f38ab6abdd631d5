#pragma once
// The LightCrafter 4500's DMD: 912 x 1140 mirrors in a diamond layout. Shared by the pattern generator, the
// simulator's projector and the tagger, so that all three agree on where each mirror is.
//
// Native images address mirror (column i, row j). The mirrors are squares turned 45 degrees; rows are half a column
// pitch apart and odd rows are shifted right by half a column (TI's DLP SDK convention for the LCR4500). On the
// surface the native image is 16:10. Orthogonal projector coordinates (x, y) measure the DMD in units of half a
// column pitch (5.4 um): the mirror centres sit on a 1824 x 1140 lattice, mirror (i, j) at
// (2i + row_shift(j) + 1, j + 0.5) with row_shift(j) = j mod 2, covering the diamond |x - cx| + |y - cy| <= 1.

#include <cmath>
#include <utility>

namespace ergbd::pattern {

struct OrthoPoint {
    double x = 0;
    double y = 0;
};

struct Dmd {
    static constexpr int kColumns = 912;
    static constexpr int kRows = 1140;
    static constexpr int kOrthoWidth = 2 * kColumns;  // 1824
    static constexpr int kOrthoHeight = kRows;        // 1140
    static constexpr bool kOddRowsShiftRight = true;  // TI's convention; a flipped mount mirrors it
    static constexpr double kMirrorPitchUm = 7.6;     // along the diamond's side
    static constexpr double kOrthoUnitUm = 5.4;       // half a column pitch = one row pitch (7.6 / sqrt 2)

    /// How far right (in orthogonal units, 0 or 1) the mirrors of `row` sit.
    static constexpr int row_shift(int row) { return kOddRowsShiftRight ? (row & 1) : 1 - (row & 1); }
    /// The centre of mirror (column, row) in orthogonal coordinates.
    static constexpr OrthoPoint mirror_center(int column, int row) {
        return {2.0 * column + row_shift(row) + 1.0, row + 0.5};
    }
    /// The column of the mirror in `row` whose diamond holds orthogonal x at the row's centre line; may be outside
    /// [0, kColumns) near the edges.
    static int column_at(double x, int row) { return static_cast<int>(std::floor((x - row_shift(row)) / 2.0)); }
    /// The orthogonal x of the centre line of a vertical line of native columns [first, first + width): one row
    /// parity is centred at 2 first + width, the other half a column right, so the line's centre is between them.
    static constexpr double line_center_x(int first_column, int width) { return 2.0 * first_column + width + 0.5; }
    /// The mirror whose diamond holds orthogonal point (x, y) (the nearest centre in the L1 norm), as column and row;
    /// either may be outside the DMD near its edges.
    static std::pair<int, int> mirror_at(double x, double y) {
        const int r0 = static_cast<int>(std::floor(y));
        std::pair<int, int> best{0, r0};
        double best_d = 1e300;
        for (int row = r0 - 1; row <= r0 + 1; ++row) {
            const int column = static_cast<int>(std::lround((x - row_shift(row) - 1.0) / 2.0));
            const OrthoPoint c = mirror_center(column, row);
            const double d = std::abs(x - c.x) + std::abs(y - c.y);
            if (d < best_d) {
                best_d = d;
                best = {column, row};
            }
        }
        return best;
    }
    static constexpr bool contains(int column, int row) {
        return column >= 0 && column < kColumns && row >= 0 && row < kRows;
    }
};

}  // namespace ergbd::pattern
