#include "ergbd/pattern/render.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

namespace ergbd::pattern {
namespace {

void draw_depth(const Sequence& seq, int m, cv::Mat1b& img) {
    if (!seq.lines.empty()) {
        const Line& l = seq.lines[static_cast<std::size_t>(m)];
        img.colRange(l.first_column, l.first_column + l.width).setTo(255);
        return;
    }
    for (const Dot& d : seq.dots[static_cast<std::size_t>(m)]) {
        const double half = d.size / 2.0;
        const int row0 = std::max(0, static_cast<int>(std::floor(d.center.y - half)));
        const int row1 = std::min(Dmd::kRows - 1, static_cast<int>(std::ceil(d.center.y + half)));
        for (int row = row0; row <= row1; ++row) {
            const int col0 = std::max(0, Dmd::column_at(d.center.x - half, row) - 1);
            const int col1 = std::min(Dmd::kColumns - 1, Dmd::column_at(d.center.x + half, row) + 1);
            for (int col = col0; col <= col1; ++col) {
                const OrthoPoint c = Dmd::mirror_center(col, row);
                if (std::abs(c.x - d.center.x) < half && std::abs(c.y - d.center.y) < half) img(row, col) = 255;
            }
        }
    }
}

}  // namespace

cv::Vec3b led_colour(Led led) {
    if (led == Led::Blue) return {255, 120, 40};  // pure blue is too dark to see on a dark tile
    const auto bits = static_cast<unsigned>(led);
    return {static_cast<unsigned char>((bits & 4) ? 255 : 0), static_cast<unsigned char>((bits & 2) ? 255 : 0),
            static_cast<unsigned char>((bits & 1) ? 255 : 0)};
}

cv::Mat1b render_native(const Sequence& seq, int p) {
    cv::Mat1b img(Dmd::kRows, Dmd::kColumns, static_cast<unsigned char>(0));
    const Pattern& pattern = seq.patterns.at(static_cast<std::size_t>(p));
    switch (pattern.kind) {
        case PatternKind::Blank:
            break;
        case PatternKind::Solid:
            img.setTo(255);
            break;
        case PatternKind::Lines:
        case PatternKind::Dots:
        case PatternKind::RandomDots:
            draw_depth(seq, pattern.depth_index, img);
            break;
        case PatternKind::DepthUnion:
            for (int m = 0; m < seq.spec.count; ++m) draw_depth(seq, m, img);
            break;
        case PatternKind::Mask:
            for (int row = 0; row < Dmd::kRows; ++row) {
                for (int column = 0; column < Dmd::kColumns; ++column) {
                    if (seq.mask_of(column, row) == pattern.mask_index) img(row, column) = 255;
                }
            }
            break;
    }
    return img;
}

cv::Mat1b render_preview(const cv::Mat1b& native) {
    CV_Assert(native.rows == Dmd::kRows && native.cols == Dmd::kColumns);
    cv::Mat1b preview(Dmd::kOrthoHeight, Dmd::kOrthoWidth, static_cast<unsigned char>(0));
    for (int v = 0; v < preview.rows; ++v) {
        const unsigned char* src = native.ptr<unsigned char>(v);
        unsigned char* dst = preview.ptr<unsigned char>(v);
        const int shift = Dmd::row_shift(v);  // the row's mirrors sit 0 or 1 cell to the right
        for (int u = shift; u < std::min(preview.cols, shift + 2 * Dmd::kColumns); ++u) dst[u] = src[(u - shift) / 2];
    }
    return preview;
}

cv::Mat3b contact_sheet(const Sequence& seq, int columns) {
    constexpr int kTileW = 228;  // an eighth of the orthogonal width
    constexpr int kTileH = 143;
    constexpr int kLabelH = 22;
    constexpr int kMargin = 6;
    const int n = static_cast<int>(seq.patterns.size());
    const int rows = (n + columns - 1) / columns;
    const int title_h = 30;
    cv::Mat3b sheet(title_h + rows * (kTileH + kLabelH + kMargin) + kMargin, columns * (kTileW + kMargin) + kMargin,
                    cv::Vec3b(40, 40, 40));
    cv::putText(sheet,
                fmt::format("{}: {} patterns, {:.3f} ms per scan ({:.1f} Hz), CP {:.1f}%", seq.name, n,
                            static_cast<double>(seq.duration_us) / 1000.0, seq.scan_rate_hz(), seq.coverage_percentage),
                {kMargin, 21}, cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    for (int p = 0; p < n; ++p) {
        const Pattern& pattern = seq.patterns[static_cast<std::size_t>(p)];
        // Thickened before it is shrunk eightfold, so that thin lines and small dots stay visible.
        cv::Mat1b preview = render_preview(render_native(seq, p));
        cv::dilate(preview, preview, cv::getStructuringElement(cv::MORPH_RECT, {7, 7}));
        cv::Mat1b small;
        cv::resize(preview, small, {kTileW, kTileH}, 0, 0, cv::INTER_AREA);
        const cv::Vec3b colour = pattern.role == Role::Id ? cv::Vec3b(128, 128, 128) : led_colour(pattern.led);
        const int x = kMargin + (p % columns) * (kTileW + kMargin);
        const int y = title_h + (p / columns) * (kTileH + kLabelH + kMargin);
        cv::Mat3b tile = sheet(cv::Rect(x, y, kTileW, kTileH));
        for (int r = 0; r < kTileH; ++r) {
            for (int c = 0; c < kTileW; ++c) {
                const float a = small(r, c) / 255.0f;
                for (int k = 0; k < 3; ++k) {
                    tile(r, c)[k] = static_cast<unsigned char>(12 + a * (colour[k] - 12));
                }
            }
        }
        cv::rectangle(sheet, cv::Rect(x - 1, y - 1, kTileW + 2, kTileH + 2), cv::Scalar(90, 90, 90));
        cv::putText(sheet, fmt::format("{} {} {}us", p, pattern.label, pattern.exposure_us), {x + 2, y + kTileH + 16},
                    cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(220, 220, 220), 1, cv::LINE_AA);
    }
    return sheet;
}

}  // namespace ergbd::pattern
