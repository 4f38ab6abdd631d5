#include "ergbd/frames/scan_accumulator.hpp"

#include <algorithm>

#include "depth_filters.hpp"
#include "scan_passes.hpp"
#include "stripes.hpp"

namespace ergbd::frames {

struct ScanAccumulator::State {
    std::shared_ptr<depth::Lookups> tables;
    FrameOptions options;
    colour::Response response;
    int width = 0, height = 0;
    std::vector<PixelScan> pixels;
    // The pixels the open scan has touched (a bit each, rows padded to whole words), and as a list when it closes.
    int words_per_row = 0;
    std::vector<std::uint64_t> touched_bits;
    PixelList touched;
    // The open scan.
    std::int32_t scan = -1;
    int sequence = 0;
    timestamp_us start = 0, end = 0;
    // Closed scans waiting to be averaged into a frame.
    std::vector<Frame> recent;
    std::array<cv::Mat, 4> work;  // a scan's images, reused when nobody holds them any more
    ScanVotes votes;
    std::vector<std::vector<Revote>> revoted;  // per stripe
    FilterScratch filter;
    std::vector<colour::PixelAnswer> answers;  // with on_scan_answers
    std::vector<Frame> frames;
    FrameStats stats;
    cv::Mat last_colour;

    // The scan's images over those of the scan before, unless someone still holds them: fresh memory costs a page
    // fault per 4 KiB, as much as the rest of the work.
    cv::Mat& image(int k, int type) {
        cv::Mat& m = work[static_cast<std::size_t>(k)];
        if (m.empty() || m.u->refcount > 1) m = cv::Mat(height, width, type);
        return m;
    }
};

ScanAccumulator::ScanAccumulator(std::shared_ptr<depth::Lookups> tables, FrameOptions options)
    : s_(std::make_unique<State>()) {
    State& s = *s_;
    s.response = options.colour.value_or(tables->rig().colour);
    s.width = tables->rig().camera.width;
    s.height = tables->rig().camera.height;
    s.tables = std::move(tables);
    s.options = std::move(options);
    s.options.average_scans = std::max(1, s.options.average_scans);
    const std::size_t n = static_cast<std::size_t>(s.width) * static_cast<std::size_t>(s.height);
    s.pixels.resize(n);
    s.words_per_row = (s.width + 63) / 64;
    s.touched_bits.resize(static_cast<std::size_t>(s.words_per_row) * static_cast<std::size_t>(s.height));
    s.votes.best.resize(n);
    s.votes.x.resize(n);
    s.votes.weight.resize(n);
    s.last_colour = cv::Mat(s.height, s.width, CV_32FC3, cv::Scalar::all(-1));
}

ScanAccumulator::~ScanAccumulator() = default;
ScanAccumulator::ScanAccumulator(ScanAccumulator&&) noexcept = default;
ScanAccumulator& ScanAccumulator::operator=(ScanAccumulator&&) noexcept = default;

const FrameStats& ScanAccumulator::stats() const {
    return s_->stats;
}
const cv::Mat& ScanAccumulator::last_colour() const {
    return s_->last_colour;
}

std::vector<Frame> ScanAccumulator::take_frames() {
    std::vector<Frame> out;
    out.swap(s_->frames);
    return out;
}

void ScanAccumulator::add(std::span<const tag::TaggedEvent> events) {
    State& s = *s_;
    const auto width = static_cast<std::size_t>(s.width);
    constexpr std::size_t kAhead = 16;  // a pixel's state is a cache miss: fetch it while the events before it go
    for (std::size_t e = 0; e < events.size(); ++e) {
        if (e + kAhead < events.size()) {
            const tag::TaggedEvent& later = events[e + kAhead];
            __builtin_prefetch(&s.pixels[static_cast<std::size_t>(later.y) * width + later.x], 1);
        }
        const tag::TaggedEvent& te = events[e];
        if (te.scan < s.scan) continue;  // before the first scan, or between scans
        if (te.scan > s.scan) {
            if (s.scan >= 0) close_scan();
            s.scan = te.scan;
            s.sequence = te.sequence;
            s.start = s.end = te.t - static_cast<timestamp_us>(te.since_onset);
        }
        const timestamp_us slot_start = te.t - static_cast<timestamp_us>(te.since_onset);
        s.start = std::min(s.start, slot_start);
        s.end = std::max(s.end, slot_start);
        PixelScan& px = s.pixels[static_cast<std::size_t>(te.y) * width + te.x];
        std::uint64_t& bits =
            s.touched_bits[static_cast<std::size_t>(te.y) * static_cast<std::size_t>(s.words_per_row) + te.x / 64];
        const std::uint64_t bit = std::uint64_t{1} << (te.x % 64);
        if ((bits & bit) == 0) {  // the scan's first event here: what the scans before left is stale
            px = PixelScan{};
            bits |= bit;
        }
        if (te.outcome == tag::Outcome::Depth && s.options.depth) {
            std::size_t slot = 0;
            while (slot < px.k.size() && px.k[slot] != te.depth_index && px.k[slot] >= 0) ++slot;
            if (slot == px.k.size()) {
                ++s.stats.rejected;  // a fifth pattern at one pixel: an outlier whatever it is
            } else {
                px.k[slot] = te.depth_index;
                if (px.count[slot] < UINT16_MAX) ++px.count[slot];
            }
        }
        if (te.channel >= 0 && te.outcome != tag::Outcome::NoPattern && te.outcome != tag::Outcome::Blank) {
            px.answer.add(te.channel, te.p == 1, te.since_onset);
        }
    }
}

void ScanAccumulator::close_scan() {
    State& s = *s_;
    Frame scan;
    scan.first_scan = scan.last_scan = s.scan;
    scan.start = s.start;
    scan.end = s.end;
    scan.sequence = s.sequence;
    collect_touched(s.touched_bits, s.words_per_row, s.width, s.height, s.touched);
    s.last_colour.release();  // so that its image can be reused
    scan.colour = s.image(2, CV_32FC3);
    if (s.options.depth) {
        scan.depth = s.image(0, CV_32F);
        scan.points = s.image(1, CV_32FC3);
        scan.temporal = s.image(3, CV_32F);
    }
    const depth::DepthLookup& lookup = s.tables->get(s.sequence);
    const Stripes stripes(s.height);
    std::vector<std::uint64_t> rejected(static_cast<std::size_t>(stripes.count), 0);
    stripes.run([&](int stripe, int y0, int y1) {
        empty_rows(scan, y0, y1);
        colour_pixels(s.pixels, s.touched.rows(y0, y1), s.response, scan.colour);
        if (s.options.depth)
            rejected[static_cast<std::size_t>(stripe)] = vote(s.pixels, s.touched, y0, y1, lookup, s.votes);
    });
    for (const std::uint64_t count : rejected) scan.rejected += count;
    if (s.options.on_scan_answers) {
        s.answers.assign(s.pixels.size(), colour::PixelAnswer{});
        for (const std::uint32_t i : s.touched.index) s.answers[i] = s.pixels[i].answer;
        s.options.on_scan_answers(s.scan, s.answers);
    }
    if (s.options.depth) {
        if (!s.options.raw) {
            s.revoted.resize(static_cast<std::size_t>(stripes.count));
            stripes.run([&](int stripe, int y0, int y1) {
                revote(s.pixels, s.touched, y0, y1, lookup, s.votes, s.revoted[static_cast<std::size_t>(stripe)]);
            });
            for (const auto& changes : s.revoted) {
                for (const auto& [i, k] : changes) s.votes.best[i] = k;
            }
        }
        const bool subpixel = s.options.subpixel && !s.options.raw;
        stripes.run([&](int, int y0, int y1) {
            if (subpixel) refine_subpixel(s.touched, y0, y1, lookup, s.votes);
            triangulate(s.touched.rows(y0, y1), lookup, s.votes, scan);
        });
        if (!s.options.raw) {
            scan.isolated = filter_depth(scan, lookup.lines() ? kLineSupport : kDotSupport, s.touched, s.filter);
        }
    }
    s.stats.rejected += scan.rejected;
    s.stats.isolated += scan.isolated;
    ++s.stats.scans;
    s.last_colour = scan.colour;
    if (!s.options.depth) return;
    s.recent.push_back(std::move(scan));
    if (s.recent.size() >= static_cast<std::size_t>(s.options.average_scans)) emit_frame();
}

void ScanAccumulator::emit_frame() {
    State& s = *s_;
    if (s.recent.size() == 1) {
        s.frames.push_back(std::move(s.recent.front()));
    } else {
        s.frames.push_back(average_scans(s.recent, s.tables->get(s.recent.back().sequence)));
    }
    s.recent.clear();
    ++s.stats.frames;
}

void ScanAccumulator::finish() {
    State& s = *s_;
    if (s.scan >= 0) close_scan();
    s.scan = -1;
    if (!s.recent.empty()) emit_frame();
}

}  // namespace ergbd::frames
