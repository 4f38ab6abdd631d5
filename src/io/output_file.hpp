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
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"

namespace ergbd::detail {

class OutputFile {
public:
    static constexpr std::size_t kFlushBytes = std::size_t{1} << 20;

    /// Writes under a partial name beside `path` until close() (text_file.hpp); a device or a pipe in place.
    explicit OutputFile(std::filesystem::path path) : path_(std::move(path)), partial_(partial_path(path_)) {
        file_ = std::fopen(partial_.c_str(), "wb");
        if (file_ == nullptr) {
            throw FileError(fmt::format("{}: cannot open for writing: {}", path_.string(), std::strerror(errno)));
        }
    }
    /// Not closed: a failed run. The partial file goes; a device or a pipe gets what was buffered.
    ~OutputFile() {
        if (file_ == nullptr) return;
        if (partial_ == path_) std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
        std::fclose(file_);
        std::error_code ec;
        if (partial_ != path_) std::filesystem::remove(partial_, ec);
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
    /// Writes what is buffered, closes and gives the file its name. Throws FileError if the disk refused.
    void close() {
        if (file_ == nullptr) return;
        flush();
        const int rc = std::fclose(file_);
        file_ = nullptr;
        if (rc != 0) {
            std::error_code ec;
            if (partial_ != path_) std::filesystem::remove(partial_, ec);
            fail("close");
        }
        commit_partial(partial_, path_);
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

    std::filesystem::path path_, partial_;
    std::FILE* file_ = nullptr;
    std::vector<std::uint8_t> buffer_;
};

}  // namespace ergbd::detail
