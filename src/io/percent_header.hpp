#pragma once
// The "% key value" text headers that open Prophesee RAW and DAT files. Internal to the library.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ergbd/io/reader.hpp"

namespace ergbd {

struct PercentHeader {
    std::vector<HeaderField> fields;  ///< in file order; "% end" is not a field
    std::uint64_t data_offset = 0;    ///< first byte after the header
    bool ended_by_marker = false;     ///< closed by a "% end" line (else by the first line not starting "% ")
    bool complete = true;             ///< false if `bytes` ended inside a header line

    /// The value of the first field with this key (case-insensitive), or nullptr.
    [[nodiscard]] const std::string* find(std::string_view key) const;
};

/// The whole of `text` as a decimal int, or nothing (no sign other than '-', no spaces, no trailing characters).
std::optional<int> parse_int(std::string_view text);

/// Reads header lines from the start of `bytes`. Header lines begin with "% " and end with '\n'. Lines are kept
/// as text; a header line containing a NUL byte ends the header there (it is data, not text).
PercentHeader parse_percent_header(std::span<const std::uint8_t> bytes);

}  // namespace ergbd
