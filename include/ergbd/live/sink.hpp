#pragma once
// Where a live run's results go: one interface for a folder of frames, a file of tagged events, and (their own
// stages) ROS topics, bags and the viewer. Sinks run on a thread of their own, in the order they were given.

#include <chrono>
#include <span>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/frames/frame.hpp"
#include "ergbd/tag/tagged_event.hpp"

namespace ergbd::live {

struct RunReport;
struct Status;

/// What the reconstruction handed over since the last time: frames completed, and the events it tagged (only if a
/// sink wants them) with each pixel's colour at the time.
struct Output {
    std::vector<frames::Frame> frames;
    std::vector<tag::TaggedEvent> tagged;
    cv::Mat colour;       ///< CV_32FC3 linear RGB, negative none: the colour of the tagged events' pixels
    bool at_end = false;  ///< the stream's last: its frame may hold a scan cut short
};

class Sink {
public:
    virtual ~Sink() = default;
    /// Whether Output::tagged should be filled for it (tagging costs nothing more; copying them does).
    [[nodiscard]] virtual bool wants_tagged() const { return false; }
    /// On the sinks' thread, in order. A sink slower than the events makes the run drop scans (when paced).
    virtual void take(const Output& output) = 0;
    /// Whether take_events() should be called (the camera's events as they came, for a topic or a bag).
    [[nodiscard]] virtual bool wants_events() const { return false; }
    /// On the source's thread, each batch as it is read (before the reconstruction), with when it came: keep it
    /// short, the source waits for it.
    virtual void take_events(const EventBatch& /*batch*/, std::chrono::steady_clock::time_point /*arrived*/) {}
    /// On the caller's thread, each status period: what the run is doing (for diagnostics).
    virtual void take_status(const Status& /*status*/) {}
    /// After the last take(), with the run's report: flush and close.
    virtual void finish(const RunReport& report) = 0;
};

}  // namespace ergbd::live
