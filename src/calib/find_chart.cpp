#include "ergbd/calib/find_chart.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "ergbd/calib/colour.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"

namespace ergbd::calib {

cv::Mat1f on_event_counts(const std::filesystem::path& recording, cv::Size image) {
    cv::Mat1f counts(image, 0.0f);
    auto reader = open_reader(recording);
    EventBatch batch;
    while (reader->read(batch)) {
        for (const EventCD& e : batch.cd) {
            if (e.p == 1 && e.x < image.width && e.y < image.height) counts(e.y, e.x) += 1;
        }
    }
    return counts;
}

namespace {

struct Square {
    cv::Point2d centre;
    double area = 0;
};

// The bright squares: log counts, smoothed over the depth lines' spacing, above the second of two Otsu thresholds
// (the first parts the scene from the dark: the board, lit by every line, and the patches), each a component of a
// plausible size and shape.
std::vector<Square> bright_squares(const cv::Mat1f& counts) {
    cv::Mat1f level;
    cv::log(counts + 1.0f, level);
    cv::blur(level, level, {9, 9});
    double lo = 0, hi = 0;
    cv::minMaxLoc(level, &lo, &hi);
    if (!(hi > lo)) return {};
    cv::Mat1b bytes;
    level.convertTo(bytes, CV_8U, 255.0 / (hi - lo), -255.0 * lo / (hi - lo));
    cv::Mat1b scene;
    const double first = cv::threshold(bytes, scene, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    std::vector<std::uint8_t> lit;
    for (int y = 0; y < bytes.rows; ++y) {
        for (int x = 0; x < bytes.cols; ++x) {
            if (bytes(y, x) > first) lit.push_back(bytes(y, x));
        }
    }
    if (lit.size() < 16) return {};
    cv::Mat1b mask;
    const double second = cv::threshold(cv::Mat1b(lit, false), mask, 0, 255, cv::THRESH_BINARY | cv::THRESH_OTSU);
    cv::threshold(bytes, mask, second, 255, cv::THRESH_BINARY);
    cv::morphologyEx(mask, mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_RECT, {3, 3}));
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    std::vector<Square> squares;
    for (int i = 1; i < n; ++i) {
        const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
        const int area = stats.at<int>(i, cv::CC_STAT_AREA);
        // Square-ish and filled: a patch seen at an angle is still within these.
        if (area < 16 || w > 2.5 * h || h > 2.5 * w || area < 0.5 * w * h) continue;
        squares.push_back({{centroids.at<double>(i, 0), centroids.at<double>(i, 1)}, static_cast<double>(area)});
    }
    // The patches are alike in size: keep those within a factor of 2.5 of the median.
    if (squares.empty()) return squares;
    std::vector<double> areas;
    for (const auto& s : squares) areas.push_back(s.area);
    std::nth_element(areas.begin(), areas.begin() + static_cast<long>(areas.size() / 2), areas.end());
    const double median = areas[areas.size() / 2];
    std::erase_if(squares, [&](const Square& s) { return s.area < median / 2.5 || s.area > median * 2.5; });
    return squares;
}

}  // namespace

std::vector<eval::Patch> find_chart(const std::filesystem::path& recording, cv::Size image) {
    const cv::Mat1f counts = on_event_counts(recording, image);
    const std::vector<Square> squares = bright_squares(counts);
    const auto refuse = [&](const std::string& why) {
        throw InputError(
            recording.string(), std::nullopt,
            fmt::format("no colour checker found ({}). It is found under solid colour flashes (modes 1 and 3, such as "
                        "M3L45), which light the whole chart; else give --chart with its corner patches' "
                        "centres",
                        why));
    };
    if (squares.size() < 16) refuse(fmt::format("{} bright squares, a chart shows 23 or 24", squares.size()));
    // The grid's pitch and direction: each square's nearest neighbour.
    std::vector<double> pitches, angles;
    for (const auto& a : squares) {
        double best = 1e18;
        cv::Point2d to;
        for (const auto& b : squares) {
            const double d = cv::norm(b.centre - a.centre);
            if (&a != &b && d < best) {
                best = d;
                to = b.centre - a.centre;
            }
        }
        pitches.push_back(best);
        // The direction folded into [0, 90) degrees: rows and columns alike.
        double angle = std::atan2(to.y, to.x);
        angle = std::fmod(angle + 2 * std::numbers::pi, std::numbers::pi / 2);
        angles.push_back(angle);
    }
    std::nth_element(pitches.begin(), pitches.begin() + static_cast<long>(pitches.size() / 2), pitches.end());
    const double pitch = pitches[pitches.size() / 2];
    // A circular mean of the folded directions (period 90 degrees).
    double c = 0, s = 0;
    for (const double a : angles) {
        c += std::cos(4 * a);
        s += std::sin(4 * a);
    }
    const double theta = std::atan2(s, c) / 4;
    const cv::Point2d u(std::cos(theta), std::sin(theta)), v(-std::sin(theta), std::cos(theta));
    // Grid indices: positions along the two directions in pitches from the first square.
    std::vector<std::array<int, 2>> index;
    int min_i = 1 << 20, max_i = -(1 << 20), min_j = 1 << 20, max_j = -(1 << 20);
    for (const auto& q : squares) {
        const cv::Point2d d = q.centre - squares.front().centre;
        const int i = static_cast<int>(std::lround(d.dot(u) / pitch));
        const int j = static_cast<int>(std::lround(d.dot(v) / pitch));
        index.push_back({i, j});
        min_i = std::min(min_i, i), max_i = std::max(max_i, i), min_j = std::min(min_j, j), max_j = std::max(max_j, j);
    }
    const int columns = max_i - min_i + 1, rows = max_j - min_j + 1;
    const bool wide = columns == 6 && rows == 4, tall = columns == 4 && rows == 6;
    if (!wide && !tall) refuse(fmt::format("the bright squares make a {} x {} grid, a chart is 6 x 4", columns, rows));
    // An affine map from grid indices to the image, by least squares over the squares found.
    cv::Mat A(static_cast<int>(squares.size()), 3, CV_64F), bx(static_cast<int>(squares.size()), 1, CV_64F),
        by(static_cast<int>(squares.size()), 1, CV_64F);
    for (std::size_t k = 0; k < squares.size(); ++k) {
        const int r = static_cast<int>(k);
        A.at<double>(r, 0) = index[k][0] - min_i;
        A.at<double>(r, 1) = index[k][1] - min_j;
        A.at<double>(r, 2) = 1;
        bx.at<double>(r) = squares[k].centre.x;
        by.at<double>(r) = squares[k].centre.y;
    }
    cv::Mat px, py;
    cv::solve(A, bx, px, cv::DECOMP_SVD);
    cv::solve(A, by, py, cv::DECOMP_SVD);
    const auto at = [&](double i, double j) {
        return cv::Point2d(px.at<double>(0) * i + px.at<double>(1) * j + px.at<double>(2),
                           py.at<double>(0) * i + py.at<double>(1) * j + py.at<double>(2));
    };
    // The corners, clockwise in the image; black is the darkest, white the next along the long edge.
    const double ci = columns - 1, cj = rows - 1;
    std::array<cv::Point2d, 4> corner{at(0, 0), at(ci, 0), at(ci, cj), at(0, cj)};
    if ((corner[1] - corner[0]).cross(corner[2] - corner[1]) < 0) std::swap(corner[1], corner[3]);
    const auto level_at = [&](const cv::Point2d& p) {
        const int half = std::max(1, static_cast<int>(pitch / 6));
        const cv::Rect r =
            cv::Rect(static_cast<int>(p.x) - half, static_cast<int>(p.y) - half, 2 * half + 1, 2 * half + 1) &
            cv::Rect(0, 0, counts.cols, counts.rows);
        return r.area() > 0 ? cv::mean(counts(r))[0] : 0.0;
    };
    std::size_t black = 0;
    for (std::size_t k = 1; k < 4; ++k) {
        if (level_at(corner[k]) < level_at(corner[black])) black = k;
    }
    // Clockwise from dark skin: dark skin, bluish green, black, white. Black's neighbour along the long edge is white.
    const auto next = [](std::size_t k, int step) { return (k + 4 + static_cast<std::size_t>(step + 4)) % 4; };
    const double edge_after = cv::norm(corner[next(black, 1)] - corner[black]);
    const double edge_before = cv::norm(corner[next(black, -1)] - corner[black]);
    // White follows black clockwise when that edge is the long one; else the chart is the other way round (seen
    // from behind, or the grid's orientation the other way): refuse rather than guess.
    if (!(edge_after > edge_before)) {
        refuse("its darkest corner is not where black's is on a chart seen from the front");
    }
    const std::array<cv::Point2d, 4> reading{corner[next(black, 2)], corner[next(black, 3)], corner[black],
                                             corner[next(black, 1)]};
    // Each patch's square half the pitch wide: well inside it (patches are ~0.8 of the pitch), away from its edges.
    return chart_from_corners(reading, image, std::max(3, static_cast<int>(pitch / 2)));
}

}  // namespace ergbd::calib
