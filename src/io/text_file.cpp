#include "ergbd/io/text_file.hpp"

#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"

namespace ergbd {

std::filesystem::path partial_path(const std::filesystem::path& path) {
    std::error_code ec;
    if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec)) return path;
    return path.parent_path() / (path.stem().string() + ".part" + path.extension().string());
}

void commit_partial(const std::filesystem::path& partial, const std::filesystem::path& path) {
    if (partial == path) return;
    std::error_code ec;
    std::filesystem::rename(partial, path, ec);
    if (ec) {
        std::filesystem::remove(partial, ec);
        throw FileError(fmt::format("{}: cannot give the complete file its name: {}", path.string(), ec.message()));
    }
}

void write_text_file(const std::filesystem::path& path, std::string_view text) {
    const auto partial = partial_path(path);
    {
        std::ofstream out(partial, std::ios::binary);
        out << text;
        out.close();
        if (!out) {
            std::error_code ec;
            if (partial != path) std::filesystem::remove(partial, ec);
            throw FileError(fmt::format("{}: cannot write", path.string()));
        }
    }
    commit_partial(partial, path);
}

}  // namespace ergbd
