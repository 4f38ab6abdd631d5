#include "ergbd/frames/frame_files.hpp"

#include <cstring>
#include <fstream>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/image/colour_map.hpp"
#include "ergbd/image/depth_image.hpp"
#include "ergbd/image/image_file.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"

namespace ergbd::frames {

std::string frame_file_names() {
    std::string names;
    for (const FrameFile& f : kFrameFiles) names += fmt::format("{}{}", names.empty() ? "" : ", ", f.name);
    return names;
}

Frame read_frame(const std::filesystem::path& dir, const std::string& stem, const rig::Intrinsics& camera) {
    const auto path = [&](std::string_view name) { return dir / (stem + std::string(name)); };
    const cv::Mat depth = image::read_image(path(kFrameFiles[1].name), cv::IMREAD_UNCHANGED);
    const cv::Mat srgb = image::read_image(path(kFrameFiles[3].name), cv::IMREAD_COLOR);
    const cv::Size size(camera.width, camera.height);
    if (depth.type() != CV_32F || depth.size() != size) {
        throw FileError(fmt::format("{}: expected a {}x{} 32-bit float depth image (the rig's camera)",
                                    path(kFrameFiles[1].name).string(), size.width, size.height));
    }
    if (srgb.size() != size) {
        throw FileError(fmt::format("{}: expected a {}x{} colour image", path(kFrameFiles[3].name).string(), size.width,
                                    size.height));
    }
    Frame frame;
    frame.depth = depth;
    frame.points = cv::Mat3f(size, cv::Vec3f(0, 0, 0));
    frame.colour = cv::Mat3f(size, cv::Vec3f(-1, -1, -1));
    for (int y = 0; y < size.height; ++y) {
        for (int x = 0; x < size.width; ++x) {
            const float z = depth.at<float>(y, x);
            if (z > 0) {
                const Eigen::Vector3d p = camera.ray(x, y) * z;
                frame.points.at<cv::Vec3f>(y, x) = cv::Vec3f(float(p.x()), float(p.y()), float(p.z()));
            }
            const cv::Vec3b& bgr = srgb.at<cv::Vec3b>(y, x);
            if (bgr != cv::Vec3b(0, 0, 0)) {  // black: none
                const Eigen::Vector3f rgb = colour::srgb_to_linear({bgr[2], bgr[1], bgr[0]});
                frame.colour.at<cv::Vec3f>(y, x) = cv::Vec3f(rgb.x(), rgb.y(), rgb.z());
            }
        }
    }
    return frame;
}

std::size_t write_ply(const std::filesystem::path& path, const cv::Mat3f& points, const cv::Mat3f& colour) {
    std::size_t n = 0;
    for (auto it = points.begin(); it != points.end(); ++it) n += (*it)[2] > 0;
    const std::filesystem::path partial = partial_path(path);
    std::ofstream out(partial, std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\ncomment ergbd: camera frame (x right, y down, z forward), mm\n"
        << "element vertex " << n
        << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
           "property uchar blue\nend_header\n";
    std::array<char, 15> record{};
    for (int y = 0; y < points.rows; ++y) {
        for (int x = 0; x < points.cols; ++x) {
            const cv::Vec3f& p = points(y, x);
            if (!(p[2] > 0)) continue;
            const cv::Vec3f& c = colour(y, x);
            std::array<int, 3> rgb{128, 128, 128};
            if (c[0] >= 0) rgb = colour::linear_to_srgb(Eigen::Vector3f(c[0], c[1], c[2]));
            std::memcpy(record.data(), &p[0], 12);  // PLY little endian, as every machine we build for
            for (std::size_t k = 0; k < 3; ++k) record[12 + k] = static_cast<char>(rgb[k]);
            out.write(record.data(), static_cast<std::streamsize>(record.size()));
        }
    }
    out.close();
    if (!out) {
        std::error_code ec;
        std::filesystem::remove(partial, ec);
        throw FileError(fmt::format("{}: cannot write", path.string()));
    }
    commit_partial(partial, path);
    return n;
}

std::vector<std::filesystem::path> write_frame(const Frame& frame, const std::filesystem::path& dir,
                                               const std::string& stem) {
    std::vector<std::filesystem::path> files;
    for (const FrameFile& f : kFrameFiles) files.push_back(dir / (stem + std::string(f.name)));
    // In kFrameFiles' order.
    const cv::Mat1f depth = frame.depth, temporal = frame.temporal;
    image::write_image(files[0], image::depth_mm16(depth));
    image::write_image(files[1], depth);
    const auto [lo, hi] = image::depth_display_range(depth);
    image::write_image(files[2], image::colour_mapped(depth, cv::Mat1b(depth > 0), lo, hi, "depth (mm)"));
    image::write_image(files[3], colour::to_srgb8(frame.colour));
    image::write_image(files[4],
                       image::colour_mapped(temporal, cv::Mat1b(temporal >= 0), 0, 1, "time in the scan (line order)"));
    write_ply(files[5], frame.points, frame.colour);
    return files;
}

}  // namespace ergbd::frames
