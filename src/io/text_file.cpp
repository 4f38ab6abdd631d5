#include "ergbd/io/text_file.hpp"

#include <fstream>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"

namespace ergbd {

void write_text_file(const std::filesystem::path& path, std::string_view text) {
    std::ofstream out(path, std::ios::binary);
    out << text;
    if (!out) throw FileError(fmt::format("{}: cannot write", path.string()));
}

}  // namespace ergbd
