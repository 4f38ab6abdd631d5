#pragma once
// Reading a YAML file of the pattern stage (a sequence, a session), with errors that name it. Internal.

#include <filesystem>
#include <string_view>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "ergbd/pattern/sequence.hpp"

namespace ergbd::pattern::detail {

/// The file's YAML; SequenceError naming the file (`what`: "sequence file", "session file") and the line if not.
inline YAML::Node load_yaml(const std::filesystem::path& path, std::string_view what) {
    // yaml-cpp 0.7 reads a folder as an empty stream and leaks its buffer: refused first, by name.
    if (std::filesystem::is_directory(path)) {
        throw SequenceError(fmt::format("{}: is a folder, not a {}", path.string(), what));
    }
    try {
        return YAML::LoadFile(path.string());
    } catch (const YAML::BadFile&) {
        throw SequenceError(fmt::format("{}: cannot read the file ({}: does it exist?)", path.string(), what));
    } catch (const YAML::Exception& e) {
        throw SequenceError(fmt::format("{}: line {}: {}", path.string(), e.mark.line + 1, e.msg));
    }
}

}  // namespace ergbd::pattern::detail
