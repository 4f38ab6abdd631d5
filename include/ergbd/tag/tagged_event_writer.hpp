#pragma once
// Writing tagged events: t, x, y, p, pattern, depth, X, Y, Z, r, g, b per event.
//
// Binary (the default, for speed): the 16-byte magic "ERGBD-TAGGED-v1\n", then 40-byte little-endian records:
//   int64 t (us) | uint16 x | uint16 y | int16 p | int16 pattern (-1 none) | float depth (mm, 0 none)
//   | float X | float Y | float Z (camera frame, mm) | uint8 r | uint8 g | uint8 b (sRGB, the pixel's last colour)
//   | uint8 outcome (tag::Outcome) | 4 bytes zero
// CSV: a header line and the same fields, the outcome as its number.

#include <filesystem>
#include <fstream>
#include <span>

#include <opencv2/core.hpp>

#include "ergbd/tag/tagged_event.hpp"

namespace ergbd::tag {

inline constexpr char kTaggedMagic[] = "ERGBD-TAGGED-v1\n";
inline constexpr std::size_t kTaggedRecordBytes = 40;

class TaggedEventWriter {
public:
    /// CSV if the path ends in .csv, else binary, written under a partial name until close() (io/text_file.hpp).
    /// Throws FileError if it cannot be written.
    explicit TaggedEventWriter(const std::filesystem::path& path);
    ~TaggedEventWriter();
    TaggedEventWriter(const TaggedEventWriter&) = delete;
    TaggedEventWriter& operator=(const TaggedEventWriter&) = delete;
    /// `colour`: each pixel's linear RGB (negative none), CV_32FC3.
    void write(std::span<const TaggedEvent> events, const cv::Mat& colour);
    void close();
    [[nodiscard]] std::uint64_t written() const { return written_; }

private:
    std::filesystem::path path_, partial_;
    std::ofstream out_;
    bool csv_ = false;
    std::uint64_t written_ = 0;
    std::string buffer_;
};

}  // namespace ergbd::tag
