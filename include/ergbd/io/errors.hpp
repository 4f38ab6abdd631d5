#pragma once
// Errors on bad input. Every message names the file, the byte offset (where there is one) and what was expected,
// so that a user can open the file in a hex viewer and see the problem.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace ergbd {

/// The input is not what it claims to be, or ends early. Thrown by readers and parsers.
class InputError : public std::runtime_error {
public:
    InputError(std::string file, std::optional<std::uint64_t> byte_offset, std::string problem);

    [[nodiscard]] const std::string& file() const { return file_; }
    [[nodiscard]] std::optional<std::uint64_t> byte_offset() const { return byte_offset_; }
    [[nodiscard]] const std::string& problem() const { return problem_; }

private:
    std::string file_;
    std::optional<std::uint64_t> byte_offset_;
    std::string problem_;
};

/// A file could not be opened, read or written (permissions, missing file, full disk).
class FileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace ergbd
