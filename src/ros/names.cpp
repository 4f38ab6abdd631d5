#include "ergbd/ros/names.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include <fmt/format.h>

namespace ergbd::ros {

void check_camera_name(std::string_view camera) {
    const auto ok = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    if (camera.empty() || !std::isalpha(static_cast<unsigned char>(camera.front())) ||
        !std::all_of(camera.begin(), camera.end(), ok)) {
        throw std::invalid_argument(fmt::format(
            "camera name '{}': a ROS name is a letter, then letters, digits or '_' (it names topics and frames)",
            camera));
    }
}

}  // namespace ergbd::ros
