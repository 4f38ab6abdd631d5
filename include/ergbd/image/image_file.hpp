#pragma once
// Writing and reading a picture, with an error that names the file.

#include <filesystem>

#include <opencv2/core.hpp>

namespace ergbd::image {

/// Any format OpenCV writes, from the extension. Throws FileError naming the path if it cannot.
void write_image(const std::filesystem::path& path, const cv::Mat& image);

/// As OpenCV reads it with `flags` (cv::IMREAD_*). Throws FileError naming the path if it cannot.
[[nodiscard]] cv::Mat read_image(const std::filesystem::path& path, int flags);

}  // namespace ergbd::image
