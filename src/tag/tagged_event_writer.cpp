#include "ergbd/tag/tagged_event_writer.hpp"

#include <cstring>

#include <fmt/format.h>

#include "ergbd/colour/srgb.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/io/text_file.hpp"

namespace ergbd::tag {

TaggedEventWriter::TaggedEventWriter(const std::filesystem::path& path)
    : path_(path), partial_(partial_path(path)), out_(partial_, std::ios::binary), csv_(path.extension() == ".csv") {
    if (!out_) throw FileError(fmt::format("{}: cannot create the file", path.string()));
    if (csv_) {
        out_ << "t,x,y,p,pattern,depth,X,Y,Z,r,g,b,outcome\n";
    } else {
        out_.write(kTaggedMagic, 16);
    }
}

void TaggedEventWriter::write(std::span<const TaggedEvent> events, const cv::Mat& colour) {
    buffer_.clear();
    for (const TaggedEvent& e : events) {
        std::array<int, 3> rgb{0, 0, 0};
        const cv::Vec3f c = colour.at<cv::Vec3f>(e.y, e.x);
        if (c[0] >= 0) rgb = colour::linear_to_srgb(Eigen::Vector3f(c[0], c[1], c[2]));
        const bool has_depth = e.outcome == Outcome::Depth;
        if (csv_) {
            if (has_depth) {
                fmt::format_to(std::back_inserter(buffer_), "{},{},{},{},{},{:.2f},{:.2f},{:.2f},{:.2f},{},{},{},{}\n",
                               e.t, e.x, e.y, e.p, e.pattern, e.Z, e.X, e.Y, e.Z, rgb[0], rgb[1], rgb[2],
                               static_cast<int>(e.outcome));
            } else {
                fmt::format_to(std::back_inserter(buffer_), "{},{},{},{},{},0,,,,{},{},{},{}\n", e.t, e.x, e.y, e.p,
                               e.pattern, rgb[0], rgb[1], rgb[2], static_cast<int>(e.outcome));
            }
            continue;
        }
        char r[kTaggedRecordBytes] = {};
        const float depth = has_depth ? e.Z : 0.0f;
        const float xyz[3] = {has_depth ? e.X : 0.0f, has_depth ? e.Y : 0.0f, depth};
        std::memcpy(r, &e.t, 8);
        std::memcpy(r + 8, &e.x, 2);
        std::memcpy(r + 10, &e.y, 2);
        std::memcpy(r + 12, &e.p, 2);
        std::memcpy(r + 14, &e.pattern, 2);
        std::memcpy(r + 16, &depth, 4);
        std::memcpy(r + 20, xyz, 12);
        for (int k = 0; k < 3; ++k) r[32 + k] = static_cast<char>(rgb[static_cast<std::size_t>(k)]);
        r[35] = static_cast<char>(e.outcome);
        buffer_.append(r, kTaggedRecordBytes);
    }
    out_.write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
    if (!out_) throw FileError(fmt::format("{}: cannot write", path_.string()));
    written_ += events.size();
}

void TaggedEventWriter::close() {
    if (!out_.is_open()) return;
    out_.close();
    if (!out_) throw FileError(fmt::format("{}: cannot write", path_.string()));
    commit_partial(partial_, path_);
}

TaggedEventWriter::~TaggedEventWriter() {
    if (!out_.is_open()) return;
    out_.close();  // not closed: a failed run, whose file must not look done
    std::error_code ec;
    if (partial_ != path_) std::filesystem::remove(partial_, ec);
}

}  // namespace ergbd::tag
