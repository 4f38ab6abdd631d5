#include "ergbd/frames/rate_frames.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "depth_filters.hpp"

namespace ergbd::frames {

struct RateFrames::State {
    static constexpr timestamp_us kBurstGapUs = 1000;
    // What each candidate's depth events need: how many depth patterns it has, lines or dots, a scan's duration.
    struct Kind {
        int depth_patterns = 0;
        bool lines = true;
        timestamp_us duration_us = 0;
    };
    int width = 0, height = 0;
    std::vector<Kind> kinds;
    std::size_t running = 0;  // the sequence of the latest scan
    timestamp_us period_us = 0, window_us = 0;
    timestamp_us next = 0;
    bool started = false;
    timestamp_us last_t = 0;
    std::int64_t scan = -1, first_scan = -1;
    std::vector<timestamp_us> when;  // per pixel: its latest depth event
    cv::Mat1f depth, temporal;
    cv::Mat3f points;
    PixelList with_depth;
    FilterScratch filter;
    std::vector<Frame> frames;
    FrameStats stats;
};

RateFrames::RateFrames(int width, int height, const std::vector<pattern::Sequence>& sequences, double rate_hz,
                       timestamp_us window_us)
    : s_(std::make_unique<State>()) {
    State& s = *s_;
    s.width = width;
    s.height = height;
    if (sequences.empty()) throw std::invalid_argument("fixed-rate frames: expected at least one sequence");
    for (const pattern::Sequence& q : sequences) {
        const bool lines = !q.lines.empty();
        s.kinds.push_back({static_cast<int>(lines ? q.lines.size() : q.dots.size()), lines, q.duration_us});
    }
    s.period_us = rate_hz > 0 ? static_cast<timestamp_us>(std::llround(1e6 / rate_hz)) : 0;
    s.window_us = window_us;
    if (!(rate_hz > 0 && rate_hz <= 1e6) || s.period_us < 1) {
        throw std::invalid_argument("frame rate: expected more than 0 and at most 1,000,000 Hz");
    }
    if (window_us < 0) throw std::invalid_argument("frame window: expected 0 (one scan) or more us");
    s.when.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                  std::numeric_limits<timestamp_us>::min());
    s.depth = cv::Mat1f(height, width, 0.0f);
    s.temporal = cv::Mat1f(height, width, -1.0f);
    s.points = cv::Mat3f(height, width, cv::Vec3f(0, 0, 0));
}

RateFrames::~RateFrames() = default;
RateFrames::RateFrames(RateFrames&&) noexcept = default;
RateFrames& RateFrames::operator=(RateFrames&&) noexcept = default;

const FrameStats& RateFrames::stats() const {
    return s_->stats;
}

std::vector<Frame> RateFrames::take_frames() {
    std::vector<Frame> out;
    out.swap(s_->frames);
    return out;
}

void RateFrames::add(std::span<const tag::TaggedEvent> events, const cv::Mat& colour) {
    State& s = *s_;
    for (const tag::TaggedEvent& e : events) {
        if (!s.started) {
            s.started = true;
            s.next = e.t + s.period_us;
        }
        while (e.t >= s.next) {
            emit(s.next, colour);
            s.next += s.period_us;
        }
        s.last_t = e.t;
        if (e.scan >= 0) {
            s.scan = e.scan;
            if (s.first_scan < 0) s.first_scan = e.scan;
        }
        if (e.sequence >= 0) s.running = static_cast<std::size_t>(e.sequence);
        if (e.outcome != tag::Outcome::Depth) continue;
        const std::size_t i = static_cast<std::size_t>(e.y) * static_cast<std::size_t>(s.width) + e.x;
        // A pixel's burst of events keeps its first: the later ones (refractory-spaced, jittered) are the ones that
        // stray into the next pattern's window.
        const bool same_burst = e.t - s.when[i] < State::kBurstGapUs;
        s.when[i] = e.t;
        if (same_burst) continue;
        s.depth(e.y, e.x) = e.Z;
        s.points(e.y, e.x) = {e.X, e.Y, e.Z};
        const int patterns = s.kinds[s.running].depth_patterns;
        s.temporal(e.y, e.x) =
            patterns > 1 ? static_cast<float>(e.depth_index) / static_cast<float>(patterns - 1) : 0.0f;
    }
}

void RateFrames::emit(timestamp_us at, const cv::Mat& colour) {
    State& s = *s_;
    const State::Kind& running = s.kinds[s.running];
    Frame f;
    f.start = at - (s.window_us > 0 ? s.window_us : running.duration_us);
    f.end = at;
    f.first_scan = s.first_scan;
    f.last_scan = s.scan;
    f.depth = cv::Mat(s.height, s.width, CV_32F, cv::Scalar(0));
    f.points = cv::Mat(s.height, s.width, CV_32FC3, cv::Scalar::all(0));
    f.temporal = cv::Mat(s.height, s.width, CV_32F, cv::Scalar(-1));
    // The pixels with a depth event in the window: the filters' candidates.
    s.with_depth.build(s.height, [&](int y, auto add) {
        for (int x = 0; x < s.width; ++x) {
            const auto i = static_cast<std::uint32_t>(y * s.width + x);
            if (s.when[i] <= f.start) continue;
            f.depth.at<float>(y, x) = s.depth(y, x);
            f.points.at<cv::Vec3f>(y, x) = s.points(y, x);
            f.temporal.at<float>(y, x) = s.temporal(y, x);
            if (s.depth(y, x) > 0) add(i);
        }
    });
    f.isolated = filter_depth(f, running.lines ? kLineSupport : kDotSupport, s.with_depth, s.filter);
    f.colour = colour.clone();
    s.first_scan = s.scan;
    ++s.stats.frames;
    s.stats.isolated += f.isolated;
    s.frames.push_back(std::move(f));
}

void RateFrames::finish(const cv::Mat& colour) {
    const State& s = *s_;
    if (s.started && s.last_t > s.next - s.period_us) emit(s.next, colour);
}

}  // namespace ergbd::frames
