#pragma once
// Where a reader's bytes come from: a file, or a block of memory already loaded. Readers pull fixed-size chunks,
// so memory stays bounded by the chunk size whatever the size of the file. Internal to the library.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace ergbd {

class ByteSource {
public:
    virtual ~ByteSource() = default;

    /// The next `max_bytes` bytes, or fewer only at the end of the data; empty at the end. The view stays valid
    /// until the next call.
    virtual std::span<const std::uint8_t> next(std::size_t max_bytes) = 0;
    /// Moves to an absolute byte offset.
    virtual void seek(std::uint64_t offset) = 0;
    /// The absolute offset of the next byte `next` returns.
    [[nodiscard]] virtual std::uint64_t position() const = 0;
    /// Total size in bytes.
    [[nodiscard]] virtual std::uint64_t size() const = 0;
    /// The name used in messages: the file path, or a label for memory.
    [[nodiscard]] virtual const std::string& name() const = 0;
    /// A second source over the same bytes, with a position of its own (at 0), or nullptr where the bytes cannot be
    /// read twice (a pipe, a file still being written).
    [[nodiscard]] virtual std::unique_ptr<ByteSource> open_again() const { return nullptr; }
};

/// Reads a file with plain buffered reads into one reusable buffer.
std::unique_ptr<ByteSource> open_file_source(const std::filesystem::path& path);

/// Serves bytes straight from memory (no copy). The memory must outlive the source.
std::unique_ptr<ByteSource> make_memory_source(std::span<const std::uint8_t> bytes, std::string name = "<memory>");

/// Shares the ownership of its bytes.
std::unique_ptr<ByteSource> make_shared_memory_source(std::shared_ptr<const std::vector<std::uint8_t>> bytes,
                                                      std::string name = "<memory>");

}  // namespace ergbd
