#include "byte_source.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

#include <fmt/format.h>

#include "ergbd/io/errors.hpp"

namespace ergbd {
namespace {

class FileSource final : public ByteSource {
public:
    explicit FileSource(const std::filesystem::path& path) : name_(path.string()) {
        std::error_code ec;
        if (std::filesystem::is_directory(path, ec)) {
            throw FileError(fmt::format("{}: is a directory, expected an event recording", name_));
        }
        file_ = std::fopen(name_.c_str(), "rb");
        if (file_ == nullptr) {
            throw FileError(fmt::format("{}: cannot open for reading: {}", name_, std::strerror(errno)));
        }
        if (std::fseek(file_, 0, SEEK_END) != 0) {
            std::fclose(file_);
            throw FileError(fmt::format("{}: cannot seek: {}", name_, std::strerror(errno)));
        }
        size_ = static_cast<std::uint64_t>(std::ftell(file_));
        std::rewind(file_);
    }
    ~FileSource() override { std::fclose(file_); }
    FileSource(const FileSource&) = delete;
    FileSource& operator=(const FileSource&) = delete;

    std::span<const std::uint8_t> next(std::size_t max_bytes) override {
        if (buffer_.size() < max_bytes) buffer_.resize(max_bytes);
        std::size_t got = 0;
        while (got < max_bytes) {
            const std::size_t n = std::fread(buffer_.data() + got, 1, max_bytes - got, file_);
            if (n == 0) {
                if (std::ferror(file_)) {
                    throw FileError(
                        fmt::format("{}: read error at byte {}: {}", name_, position_ + got, std::strerror(errno)));
                }
                break;
            }
            got += n;
        }
        position_ += got;
        return {buffer_.data(), got};
    }

    void seek(std::uint64_t offset) override {
        if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) {
            throw FileError(fmt::format("{}: cannot seek to byte {}: {}", name_, offset, std::strerror(errno)));
        }
        position_ = offset;
    }
    [[nodiscard]] std::uint64_t position() const override { return position_; }
    [[nodiscard]] std::uint64_t size() const override { return size_; }
    [[nodiscard]] const std::string& name() const override { return name_; }
    [[nodiscard]] std::unique_ptr<ByteSource> open_again() const override {
        return std::make_unique<FileSource>(name_);
    }

private:
    std::string name_;
    std::FILE* file_ = nullptr;
    std::uint64_t size_ = 0;
    std::uint64_t position_ = 0;
    std::vector<std::uint8_t> buffer_;
};

class MemorySource : public ByteSource {
public:
    MemorySource(std::span<const std::uint8_t> bytes, std::string name) : bytes_(bytes), name_(std::move(name)) {}

    std::span<const std::uint8_t> next(std::size_t max_bytes) override {
        const std::size_t n = std::min<std::size_t>(max_bytes, bytes_.size() - position_);
        auto view = bytes_.subspan(position_, n);
        position_ += n;
        return view;
    }
    void seek(std::uint64_t offset) override { position_ = std::min<std::uint64_t>(offset, bytes_.size()); }
    [[nodiscard]] std::uint64_t position() const override { return position_; }
    [[nodiscard]] std::uint64_t size() const override { return bytes_.size(); }
    [[nodiscard]] const std::string& name() const override { return name_; }
    [[nodiscard]] std::unique_ptr<ByteSource> open_again() const override {
        return std::make_unique<MemorySource>(bytes_, name_);
    }

private:
    std::span<const std::uint8_t> bytes_;
    std::string name_;
    std::size_t position_ = 0;
};

class SharedMemorySource final : public MemorySource {
public:
    SharedMemorySource(std::shared_ptr<const std::vector<std::uint8_t>> bytes, std::string name)
        : MemorySource(bytes ? std::span<const std::uint8_t>(*bytes) : std::span<const std::uint8_t>(),
                       std::move(name)),
          owner_(std::move(bytes)) {}
    [[nodiscard]] std::unique_ptr<ByteSource> open_again() const override {
        return std::make_unique<SharedMemorySource>(owner_, name());
    }

private:
    std::shared_ptr<const std::vector<std::uint8_t>> owner_;
};

}  // namespace

std::unique_ptr<ByteSource> open_file_source(const std::filesystem::path& path) {
    return std::make_unique<FileSource>(path);
}

std::unique_ptr<ByteSource> make_memory_source(std::span<const std::uint8_t> bytes, std::string name) {
    return std::make_unique<MemorySource>(bytes, std::move(name));
}

std::unique_ptr<ByteSource> make_shared_memory_source(std::shared_ptr<const std::vector<std::uint8_t>> bytes,
                                                      std::string name) {
    return std::make_unique<SharedMemorySource>(std::move(bytes), std::move(name));
}

}  // namespace ergbd
