#include "ergbd/image/image_file.hpp"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/io/errors.hpp"

namespace ergbd::image {

void write_image(const std::filesystem::path& path, const cv::Mat& image) {
    if (!cv::imwrite(path.string(), image)) throw FileError(fmt::format("{}: cannot write the image", path.string()));
}

}  // namespace ergbd::image
