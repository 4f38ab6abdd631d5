#include "ergbd/frames/images.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "common/files.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/sim/scene.hpp"

namespace ergbd::frames {

cv::Mat3b colour_mapped(const cv::Mat1f& values, const cv::Mat1b& valid, double lo, double hi,
                        const std::string& label) {
    const double span = hi > lo ? hi - lo : 1.0;
    cv::Mat1b level(values.size());
    for (int y = 0; y < values.rows; ++y) {
        for (int x = 0; x < values.cols; ++x) {
            level(y, x) = static_cast<uchar>(std::clamp((values(y, x) - lo) / span * 255.0, 0.0, 255.0));
        }
    }
    cv::Mat3b colour;
    cv::applyColorMap(level, colour, cv::COLORMAP_TURBO);
    colour.setTo(cv::Vec3b(0, 0, 0), valid == 0);
    const int bar = 30;
    cv::Mat3b out(colour.rows + bar, colour.cols, cv::Vec3b(255, 255, 255));
    colour.copyTo(out(cv::Rect(0, 0, colour.cols, colour.rows)));
    cv::Mat1b ramp(1, colour.cols);
    for (int x = 0; x < colour.cols; ++x) ramp(0, x) = static_cast<uchar>(x * 255 / std::max(1, colour.cols - 1));
    cv::Mat3b ramp_colour;
    cv::applyColorMap(ramp, ramp_colour, cv::COLORMAP_TURBO);
    cv::resize(ramp_colour, ramp_colour, cv::Size(colour.cols, 9), 0, 0, cv::INTER_NEAREST);
    ramp_colour.copyTo(out(cv::Rect(0, colour.rows, colour.cols, 9)));
    const auto text = [&](const std::string& s, int x) {
        cv::putText(out, s, cv::Point(x, colour.rows + bar - 6), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1,
                    cv::LINE_AA);
    };
    const auto number = [](double v) {
        return std::abs(v) >= 100 ? fmt::format("{:.0f}", v) : fmt::format("{:.3g}", v);
    };
    text(number(lo), 3);
    text(label, colour.cols / 2 - static_cast<int>(label.size()) * 3);
    const std::string h = number(hi);
    text(h, colour.cols - 8 * static_cast<int>(h.size()) - 3);
    return out;
}

cv::Mat3b to_srgb8(const cv::Mat3f& linear) {
    cv::Mat3b out(linear.size(), cv::Vec3b(0, 0, 0));
    for (int y = 0; y < linear.rows; ++y) {
        for (int x = 0; x < linear.cols; ++x) {
            const cv::Vec3f& c = linear(y, x);
            if (c[0] < 0) continue;
            const auto s = sim::linear_to_srgb(Eigen::Vector3f(c[0], c[1], c[2]));
            out(y, x) = cv::Vec3b(static_cast<uchar>(s[2]), static_cast<uchar>(s[1]), static_cast<uchar>(s[0]));
        }
    }
    return out;
}

cv::Mat1w depth_mm16(const cv::Mat1f& depth) {
    cv::Mat1w out(depth.size());
    for (int y = 0; y < depth.rows; ++y) {
        for (int x = 0; x < depth.cols; ++x) {
            const float z = depth(y, x);
            out(y, x) = z > 0 ? static_cast<std::uint16_t>(std::clamp(std::lround(z), 1L, 65535L)) : 0;
        }
    }
    return out;
}

std::pair<double, double> depth_display_range(const cv::Mat1f& depth) {
    std::vector<float> v;
    for (auto it = depth.begin(); it != depth.end(); ++it) {
        if (*it > 0) v.push_back(*it);
    }
    if (v.empty()) return {0, 1};
    std::sort(v.begin(), v.end());
    const auto at = [&](double q) { return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]; };
    double lo = at(0.01), hi = at(0.99);
    const double middle = at(0.5);
    if (hi - lo < 0.04 * middle) {  // a flat scene: show +-2% around it rather than rounding noise
        lo = std::min(lo, 0.98 * middle);
        hi = std::max(hi, 1.02 * middle);
    }
    if (hi <= lo) hi = lo + 1;
    return {lo, hi};
}

std::size_t write_ply(const std::filesystem::path& path, const cv::Mat3f& points, const cv::Mat3f& colour) {
    std::size_t n = 0;
    for (auto it = points.begin(); it != points.end(); ++it) n += (*it)[2] > 0;
    std::ofstream out(path, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\ncomment ergbd: camera frame (x right, y down, z forward), mm\n"
        << "element vertex " << n
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
           "property uchar blue\nend_header\n";
    std::vector<char> record(15);
    for (int y = 0; y < points.rows; ++y) {
        for (int x = 0; x < points.cols; ++x) {
            const cv::Vec3f& p = points(y, x);
            if (!(p[2] > 0)) continue;
            const cv::Vec3f& c = colour(y, x);
            std::array<int, 3> rgb{128, 128, 128};
            if (c[0] >= 0) rgb = sim::linear_to_srgb(Eigen::Vector3f(c[0], c[1], c[2]));
            std::memcpy(record.data(), &p[0], 12);  // PLY little endian, as every machine we build for
            for (int k = 0; k < 3; ++k)
                record[12 + static_cast<std::size_t>(k)] = static_cast<char>(rgb[static_cast<std::size_t>(k)]);
            out.write(record.data(), static_cast<std::streamsize>(record.size()));
        }
    }
    if (!out) throw FileError(fmt::format("{}: cannot write", path.string()));
    return n;
}

std::vector<std::filesystem::path> write_frame(const Frame& frame, const std::filesystem::path& dir,
                                               const std::string& stem) {
    std::vector<std::filesystem::path> files;
    const auto add = [&](const std::string& name) -> const std::filesystem::path& {
        files.push_back(dir / (stem + name));
        return files.back();
    };
    const cv::Mat1f depth = frame.depth;
    detail::write_image(add("depth.png"), depth_mm16(depth));
    detail::write_image(add("depth.tiff"), depth);
    const auto [lo, hi] = depth_display_range(depth);
    detail::write_image(add("depth_preview.png"), colour_mapped(depth, cv::Mat1b(depth > 0), lo, hi, "depth (mm)"));
    detail::write_image(add("colour.png"), to_srgb8(frame.colour));
    const cv::Mat1f temporal = frame.temporal;
    detail::write_image(add("temporal.png"),
                        colour_mapped(temporal, cv::Mat1b(temporal >= 0), 0, 1, "time in the scan (line order)"));
    write_ply(add("cloud.ply"), frame.points, frame.colour);
    return files;
}

}  // namespace ergbd::frames
