#pragma once
// The frame's passes run on OpenCV's threads, the image cut into stripes of rows. Each pass reads what the passes
// before it wrote and writes only its own stripe's pixels (or lists what it changes per stripe, applied once every
// stripe is done), so a frame is the same whatever the number of threads.

#include <algorithm>

#include <opencv2/core.hpp>

namespace ergbd::frames {

struct Stripes {
    int rows = 0, count = 1;
    explicit Stripes(int rows_) : rows(rows_), count(std::clamp(4 * cv::getNumThreads(), 1, std::max(1, rows / 16))) {}
    [[nodiscard]] int begin(int s) const { return rows * s / count; }
    [[nodiscard]] int end(int s) const { return rows * (s + 1) / count; }
    /// pass(stripe, first row, end row), the stripes in parallel.
    template <class Pass>
    void run(Pass&& pass) const {
        cv::parallel_for_(cv::Range(0, count), [&](const cv::Range& range) {
            for (int s = range.start; s < range.end; ++s) pass(s, begin(s), end(s));
        });
    }
};

}  // namespace ergbd::frames
