#pragma once
// The readers behind open_reader(). Internal to the library.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "byte_source.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"

namespace ergbd::detail {

/// Readers return the events decoded before a problem first, and raise the problem on the next call.
class DeferredError {
public:
    void set(InputError e) {
        if (!error_) error_.emplace(std::move(e));
    }
    [[nodiscard]] bool pending() const { return error_.has_value(); }
    [[noreturn]] void raise() {
        InputError e = std::move(*error_);
        error_.reset();
        throw e;
    }

private:
    std::optional<InputError> error_;
};

/// Chunks requested from a source: a multiple of every word and record size, so that only the last chunk of a
/// file can end inside a word.
inline constexpr std::size_t kChunkBytes = std::size_t{1} << 20;

/// The buffer size for a batch of `max_cd_events`: bounded, so that a huge request cannot exhaust memory.
inline std::size_t batch_capacity(std::size_t max_cd_events) {
    return std::clamp<std::size_t>(max_cd_events, 1, kMaxBatchEvents);
}

/// A reader for `source`, its format detected from its first bytes (and `path`'s extension, if any).
std::unique_ptr<EventReader> open_detected(std::unique_ptr<ByteSource> source,
                                           const std::optional<std::filesystem::path>& path,
                                           const ReaderOptions& options);

/// The first bytes of a source (up to `max_bytes`), copied, for format detection and header parsing.
std::vector<std::uint8_t> read_prefix(ByteSource& source, std::size_t max_bytes);

std::unique_ptr<EventReader> make_raw_reader(std::unique_ptr<ByteSource> source, std::span<const std::uint8_t> prefix,
                                             const ReaderOptions& options);
std::unique_ptr<EventReader> make_dat_reader(std::unique_ptr<ByteSource> source,
                                             std::unique_ptr<ByteSource> trigger_source,
                                             std::span<const std::uint8_t> prefix, const ReaderOptions& options);
std::unique_ptr<EventReader> make_aedat4_reader(std::unique_ptr<ByteSource> source, const ReaderOptions& options);
std::unique_ptr<EventReader> make_csv_reader(std::unique_ptr<ByteSource> source,
                                             std::unique_ptr<ByteSource> trigger_source, bool named_as_triggers,
                                             const ReaderOptions& options);

}  // namespace ergbd::detail
