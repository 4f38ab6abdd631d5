#include "percent_header.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>

namespace ergbd {
namespace {

bool iequals(std::string_view a, std::string_view b) {
    return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](unsigned char x, unsigned char y) {
               return std::tolower(x) == std::tolower(y);
           });
}

std::string_view trim(std::string_view s) {
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
    return s;
}

}  // namespace

std::optional<int> parse_int(std::string_view text) {
    int value = 0;
    const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc{} || ptr != text.data() + text.size()) return std::nullopt;
    return value;
}

const std::string* PercentHeader::find(std::string_view key) const {
    for (const auto& f : fields) {
        if (iequals(f.key, key)) return &f.value;
    }
    return nullptr;
}

PercentHeader parse_percent_header(std::span<const std::uint8_t> bytes) {
    PercentHeader header;
    std::size_t pos = 0;
    while (pos + 1 < bytes.size() && bytes[pos] == '%' && bytes[pos + 1] == ' ') {
        const auto begin = bytes.begin() + static_cast<std::ptrdiff_t>(pos);
        const auto newline = std::find(begin, bytes.end(), std::uint8_t{'\n'});
        if (newline == bytes.end()) {
            header.complete = false;
            break;
        }
        if (std::find(begin, newline, std::uint8_t{0}) != newline) break;  // binary: not a header line
        const std::string_view line(reinterpret_cast<const char*>(&*begin) + 2,
                                    static_cast<std::size_t>(newline - begin) - 2);
        pos = static_cast<std::size_t>(newline - bytes.begin()) + 1;
        const std::string_view text = trim(line);
        if (iequals(text, "end")) {
            header.ended_by_marker = true;
            break;
        }
        const std::size_t space = text.find_first_of(" \t");
        HeaderField field;
        field.key = std::string(text.substr(0, space));
        if (space != std::string_view::npos) field.value = std::string(trim(text.substr(space)));
        header.fields.push_back(std::move(field));
    }
    header.data_offset = pos;
    return header;
}

}  // namespace ergbd
