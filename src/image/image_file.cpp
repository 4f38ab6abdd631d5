#include "ergbd/image/image_file.hpp"

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"

namespace ergbd::image {

void write_image(const std::filesystem::path& path, const cv::Mat& image) {
    const auto partial = partial_path(path);
    bool written = false;
    try {
        written = cv::imwrite(partial.string(), image);
    } catch (const cv::Exception& e) {
        std::error_code ec;
        std::filesystem::remove(partial, ec);
        throw FileError(fmt::format("{}: cannot write the image: {}", path.string(), e.what()));
    }
    if (!written) throw FileError(fmt::format("{}: cannot write the image", path.string()));
    commit_partial(partial, path);
}

cv::Mat read_image(const std::filesystem::path& path, int flags) {
    cv::Mat image;
    try {
        image = cv::imread(path.string(), flags);
    } catch (const cv::Exception& e) {
        throw FileError(fmt::format("{}: cannot read the image: {}", path.string(), e.what()));
    }
    if (image.empty())
        throw FileError(fmt::format("{}: cannot read the image (missing, or not an image)", path.string()));
    return image;
}

}  // namespace ergbd::image
