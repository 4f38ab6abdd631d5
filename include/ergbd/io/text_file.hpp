#pragma once
// Writing files so that a failed run leaves none that looks done: each is written under a partial name beside it
// and renamed when complete. A device or a pipe (/dev/null, /dev/stdout) is written in place.

#include <filesystem>
#include <string_view>

namespace ergbd {

/// Replaces the file's content with `text`, complete or not at all. Throws FileError naming the path if it cannot.
void write_text_file(const std::filesystem::path& path, std::string_view text);

/// Where `path` is written until it is complete: "NAME.part.EXT" beside it (the extension kept, for the tools that
/// choose a format by it); `path` itself for a device or a pipe.
std::filesystem::path partial_path(const std::filesystem::path& path);
/// Gives the complete partial file its name (nothing for a device or a pipe). Throws FileError naming both.
void commit_partial(const std::filesystem::path& partial, const std::filesystem::path& path);

}  // namespace ergbd
