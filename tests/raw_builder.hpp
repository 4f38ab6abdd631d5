#pragma once
// Builds RAW recordings word by word from the documented layouts, independently of the library's encoders.

#include <cstdint>
#include <string>
#include <vector>

#include "ergbd/io/reader.hpp"
#include "test_support.hpp"

namespace ergbd::test {

struct RawBuilder {
    std::vector<std::uint8_t> bytes;

    explicit RawBuilder(const std::string& header) : bytes(header.begin(), header.end()) {}

    // EVT 3.0, 16-bit words: type in bits 15-12.
    RawBuilder& w16(unsigned type, unsigned payload) {
        append(bytes, static_cast<std::uint16_t>((type << 12) | payload));
        return *this;
    }
    // EVT 2.0, 32-bit words: type in bits 31-28.
    RawBuilder& w32(unsigned type, std::uint32_t payload) {
        append(bytes, static_cast<std::uint32_t>((type << 28) | payload));
        return *this;
    }
    RawBuilder& evt2_cd(unsigned p, unsigned x, unsigned y, unsigned t6) { return w32(p, (t6 << 22) | (x << 11) | y); }
    RawBuilder& raw_u64(std::uint64_t w) {
        append(bytes, w);
        return *this;
    }

    [[nodiscard]] std::unique_ptr<EventReader> reader(const ReaderOptions& options = {}) const {
        return open_memory_reader(std::make_shared<const std::vector<std::uint8_t>>(bytes), "built.raw", options);
    }
    [[nodiscard]] Recording read() const {
        auto r = reader();
        return read_all(*r);
    }
};

inline const std::string kEvt3Header640 = "% evt 3.0\n% format EVT3;height=480;width=640\n% end\n";
inline const std::string kEvt2Header640 = "% evt 2.0\n% format EVT2;height=480;width=640\n% end\n";

}  // namespace ergbd::test
