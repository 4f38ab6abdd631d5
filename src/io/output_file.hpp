#pragma once
// A file being written, with every failure reported as a FileError naming it. Internal to the library.

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <string>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"

namespace ergbd::detail {

class OutputFile {
public:
    explicit OutputFile(std::filesystem::path path) : path_(std::move(path)) {
        file_ = std::fopen(path_.c_str(), "wb");
        if (file_ == nullptr) {
            throw FileError(fmt::format("{}: cannot open for writing: {}", path_.string(), std::strerror(errno)));
        }
    }
    ~OutputFile() {
        if (file_ != nullptr) std::fclose(file_);
    }
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    void write(std::span<const std::uint8_t> bytes) {
        if (bytes.empty()) return;
        if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("write");
    }
    void write(std::string_view text) {
        write(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
    }
    void close() {
        if (file_ == nullptr) return;
        const int rc = std::fclose(file_);
        file_ = nullptr;
        if (rc != 0) fail("close");
    }
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
    [[noreturn]] void fail(const char* what) {
        throw FileError(fmt::format("{}: cannot {}: {}", path_.string(), what, std::strerror(errno)));
    }

    std::filesystem::path path_;
    std::FILE* file_ = nullptr;
};

}  // namespace ergbd::detail
