// The diamond DMD: where mirrors are, and that lines and dots come out straight and centred on the surface.

#include <algorithm>

#include <gtest/gtest.h>

#include "ergbd/pattern/render.hpp"

namespace ergbd::pattern {
namespace {

TEST(Dmd, MirrorCentresSitOnTheHalfColumnLattice) {
    EXPECT_DOUBLE_EQ(Dmd::mirror_center(0, 0).x, 1.0);
    EXPECT_DOUBLE_EQ(Dmd::mirror_center(0, 1).x, 2.0);  // odd rows half a column (one unit) to the right
    EXPECT_DOUBLE_EQ(Dmd::mirror_center(911, 1139).x, 1824.0);
    EXPECT_DOUBLE_EQ(Dmd::mirror_center(5, 7).y, 7.5);
    for (int row : {0, 1, 2, 3}) {
        for (int column : {0, 1, 400, 911}) {
            const OrthoPoint c = Dmd::mirror_center(column, row);
            // Anywhere within the diamond's row extent maps back to the mirror.
            for (double dx : {-0.99, -0.5, 0.0, 0.5, 0.99}) EXPECT_EQ(Dmd::column_at(c.x + dx, row), column);
        }
    }
}

TEST(Dmd, EveryPointBelongsToTheDiamondAroundIt) {
    // Points inside mirror (i, j)'s diamond map to it; the diamonds tile the plane.
    for (int row : {0, 1, 2, 570, 1139}) {
        for (int column : {0, 3, 455, 911}) {
            const OrthoPoint c = Dmd::mirror_center(column, row);
            for (double dx : {-0.9, -0.45, 0.0, 0.3, 0.9}) {
                for (double dy : {-0.45, 0.0, 0.05, 0.45}) {
                    if (std::abs(dx) + std::abs(dy) >= 0.99) continue;
                    EXPECT_EQ(Dmd::mirror_at(c.x + dx, c.y + dy), std::make_pair(column, row)) << dx << "," << dy;
                }
            }
        }
    }
    // A point near a diamond's top corner belongs to the row above, half a column over.
    const OrthoPoint c = Dmd::mirror_center(10, 5);
    EXPECT_EQ(Dmd::mirror_at(c.x + 0.9, c.y - 0.95).second, 4);
}

// The x of the centroid of the lit mirrors' centres in `row`, or NaN if none.
double row_centroid(const cv::Mat1b& native, int row) {
    double sum = 0;
    int n = 0;
    for (int c = 0; c < native.cols; ++c) {
        if (native(row, c) != 0) {
            sum += Dmd::mirror_center(c, row).x;
            ++n;
        }
    }
    return n > 0 ? sum / n : std::nan("");
}

TEST(Dmd, ALineOfNativeColumnsIsStraightOnTheSurface) {
    SequenceSpec spec = parse_sequence_name("M2L3");
    spec.line_width = 3;
    spec.line_gap = 100;
    spec.first_column = 200;
    const Sequence seq = make_sequence(spec);
    for (int m = 0; m < 3; ++m) {
        const cv::Mat1b native = render_native(seq, seq.depth_pattern(m));
        const double center = seq.lines[static_cast<std::size_t>(m)].center_x();
        EXPECT_DOUBLE_EQ(center, 2.0 * (200 + 103 * m) + 3 + 0.5);
        for (int row = 0; row < Dmd::kRows; row += 2) {
            // Each pair of rows is centred on the line's centre: no drift from top to bottom.
            EXPECT_DOUBLE_EQ((row_centroid(native, row) + row_centroid(native, row + 1)) / 2, center) << row;
            EXPECT_DOUBLE_EQ(row_centroid(native, row + 1) - row_centroid(native, row), 1.0) << row;
        }
    }
}

TEST(Dmd, PreviewShowsEachMirrorAsTwoCellsOfItsRow) {
    SequenceSpec spec = parse_sequence_name("M2L1");
    spec.first_column = 300;
    spec.line_width = 2;
    const Sequence seq = make_sequence(spec);
    const cv::Mat1b preview = render_preview(render_native(seq, 1));
    ASSERT_EQ(preview.cols, 1824);
    ASSERT_EQ(preview.rows, 1140);
    for (int row : {0, 1, 500, 1139}) {
        const int start = 2 * 300 + (row & 1);
        for (int u = 0; u < preview.cols; ++u) {
            EXPECT_EQ(preview(row, u) != 0, u >= start && u < start + 4) << row << "," << u;
        }
    }
}

TEST(Dmd, DotCentroidsLandWhereTheyWereAsked) {
    for (const char* name : {"M2D9", "M2R5"}) {
        const Sequence seq = make_sequence(parse_sequence_name(name));
        int checked = 0;
        for (int m = 0; m < seq.spec.count; ++m) {
            const cv::Mat1b native = render_native(seq, seq.depth_pattern(m));
            for (const Dot& d : seq.dots[static_cast<std::size_t>(m)]) {
                double sx = 0;
                double sy = 0;
                int n = 0;
                for (int row = static_cast<int>(d.center.y) - d.size; row <= static_cast<int>(d.center.y) + d.size;
                     ++row) {
                    for (int col = static_cast<int>(d.center.x / 2) - d.size;
                         col <= static_cast<int>(d.center.x / 2) + d.size; ++col) {
                        if (!Dmd::contains(col, row) || native(row, col) == 0) continue;
                        const OrthoPoint c = Dmd::mirror_center(col, row);
                        if (std::abs(c.x - d.center.x) > d.size || std::abs(c.y - d.center.y) > d.size) continue;
                        sx += c.x;
                        sy += c.y;
                        ++n;
                    }
                }
                // Random dots may overlap their neighbours: check the ones that stand alone.
                const auto& set = seq.dots[static_cast<std::size_t>(m)];
                const bool alone = std::none_of(set.begin(), set.end(), [&](const Dot& o) {
                    return &o != &d && std::abs(o.center.x - d.center.x) < 3 * d.size &&
                           std::abs(o.center.y - d.center.y) < 3 * d.size;
                });
                if (!alone) continue;
                ++checked;
                ASSERT_EQ(n, 13) << name;  // a 6-unit dot: 3 + 2 + 3 + 2 + 3 mirrors
                EXPECT_DOUBLE_EQ(sx / n, d.center.x) << name;
                EXPECT_DOUBLE_EQ(sy / n, d.center.y) << name;
            }
        }
        EXPECT_GT(checked, 100) << name;
    }
}

}  // namespace
}  // namespace ergbd::pattern
