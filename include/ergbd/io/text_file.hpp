#pragma once
// Writing a small text file (a summary, a table), with an error that names it.

#include <filesystem>
#include <string_view>

namespace ergbd {

/// Replaces the file's content with `text`. Throws FileError naming the path if it cannot.
void write_text_file(const std::filesystem::path& path, std::string_view text);

}  // namespace ergbd
