#pragma once
// Writing small output files with errors that name them (private to the library).

#include <filesystem>
#include <fstream>
#include <string>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/io/errors.hpp"

namespace ergbd::detail {

inline void write_image(const std::filesystem::path& path, const cv::Mat& image) {
    if (!cv::imwrite(path.string(), image)) throw FileError(fmt::format("{}: cannot write the image", path.string()));
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw FileError(fmt::format("{}: cannot write", path.string()));
}

}  // namespace ergbd::detail
