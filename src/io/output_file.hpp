#pragma once
// A file being written through a buffer, with every failure reported as a FileError naming it. Internal to the
// library.

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <span>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"

namespace ergbd::detail {

class OutputFile {
public:
    static constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

    explicit OutputFile(std::filesystem::path path) : path_(std::move(path)) {
        file_ = std::fopen(path_.c_str(), "wb");
        if (file_ == nullptr) {
            throw FileError(fmt::format("{}: cannot open for writing: {}", path_.string(), std::strerror(errno)));
        }
    }
    /// Flushes and closes, ignoring errors: call close() to see them.
    ~OutputFile() {
        if (file_ == nullptr) return;
        std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
        std::fclose(file_);
    }
    OutputFile(const OutputFile&) = delete;
    OutputFile& operator=(const OutputFile&) = delete;

    /// Bytes appended here are written by flush_if_full() and close().
    std::vector<std::uint8_t>& buffer() { return buffer_; }
    void flush_if_full() {
        if (buffer_.size() >= kFlushBytes) flush();
    }
    void write(std::span<const std::uint8_t> bytes) {
        buffer_.insert(buffer_.end(), bytes.begin(), bytes.end());
        flush_if_full();
    }
    void write(std::string_view text) {
        write(std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
    }
    /// Writes what is buffered and closes. Throws FileError if the disk refused.
    void close() {
        if (file_ == nullptr) return;
        flush();
        const int rc = std::fclose(file_);
        file_ = nullptr;
        if (rc != 0) fail("close");
    }
    [[nodiscard]] const std::filesystem::path& path() const { return path_; }

private:
    void flush() {
        if (!buffer_.empty() && std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) {
            fail("write");
        }
        buffer_.clear();
    }
    [[noreturn]] void fail(const char* what) {
        throw FileError(fmt::format("{}: cannot {}: {}", path_.string(), what, std::strerror(errno)));
    }

    std::filesystem::path path_;
    std::FILE* file_ = nullptr;
    std::vector<std::uint8_t> buffer_;
};

}  // namespace ergbd::detail
