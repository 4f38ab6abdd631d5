#pragma once
// A frame as files a user opens: the depth in the depth cameras' convention and as floats, pictures of depth,
// colour and the temporal map, and the coloured point cloud.

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/frames/frame.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::frames {

struct FrameFile {
    std::string_view name;
    std::string_view content;
};

/// What write_frame() writes, in this order: the one list the tool, its help and the docs take the names from.
inline constexpr std::array<FrameFile, 6> kFrameFiles{{
    {"depth.png", "depth, 16-bit PNG in mm, 0 none: the RealSense convention"},
    {"depth.tiff", "depth, 32-bit float TIFF in mm, 0 none"},
    {"depth_preview.png", "depth colour-mapped, with its scale"},
    {"colour.png", "colour, 8-bit sRGB, black none"},
    {"temporal.png", "which line or dot lit each pixel, in scan order: the paper's temporal map"},
    {"cloud.ply", "the coloured point cloud, binary PLY, camera frame, mm"},
}};

/// "depth.png, depth.tiff, ..., cloud.ply".
std::string frame_file_names();

/// Writes kFrameFiles into `dir`, each name prefixed by `stem`. Returns the paths. Throws FileError naming a file it
/// cannot write.
std::vector<std::filesystem::path> write_frame(const Frame& frame, const std::filesystem::path& dir,
                                               const std::string& stem = "");

/// The frame write_frame() wrote into `dir` with `stem`, read back from its depth (the float TIFF) and colour: depth,
/// points (through `camera`'s rays) and colour; the temporal map is only a picture there, so it stays empty.
/// Throws FileError naming a file that is missing or not what write_frame() writes.
Frame read_frame(const std::filesystem::path& dir, const std::string& stem, const rig::Intrinsics& camera);

/// Binary little-endian PLY with x, y, z (float, mm) and red, green, blue (uchar) of every pixel with depth;
/// colourless pixels are grey. Returns the number of points.
std::size_t write_ply(const std::filesystem::path& path, const cv::Mat3f& points, const cv::Mat3f& colour);

}  // namespace ergbd::frames
