#pragma once
// A progress line on stderr for the tool's long jobs: shown once the job has run for a while, redrawn at most five
// times a second, ended with a newline if it was shown.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>

#include <fmt/format.h>

namespace ergbd::cli {

class ProgressLine {
public:
    explicit ProgressLine(std::chrono::milliseconds quiet = std::chrono::milliseconds(1000)) : quiet_(quiet) {}

    /// Whether a redraw is due now; if so, call show().
    [[nodiscard]] bool due() {
        const auto now = Clock::now();
        if (now - start_ < quiet_ || now - last_ < std::chrono::milliseconds(200)) return false;
        last_ = now;
        return true;
    }
    void show(const std::string& text) {
        shown_ = true;
        fmt::print(stderr, "\r{}", text);
        std::fflush(stderr);
    }
    /// Ends the line, if it was shown, with `last` (the job at 100%).
    void finish(const std::string& last = {}) {
        if (!shown_) return;
        if (!last.empty()) fmt::print(stderr, "\r{}", last);
        fmt::print(stderr, "\n");
    }
    /// "label [#####.....]  42.0%  1.2 s"
    [[nodiscard]] std::string bar(const std::string& label, double fraction) const {
        const int width = 30;
        fraction = std::clamp(fraction, 0.0, 1.0);
        const int filled = static_cast<int>(fraction * width + 0.5);
        return fmt::format("{} [{}{}] {:5.1f}%  {:.1f} s", label, std::string(static_cast<std::size_t>(filled), '#'),
                           std::string(static_cast<std::size_t>(width - filled), '.'), 100 * fraction, seconds());
    }
    [[nodiscard]] double seconds() const { return std::chrono::duration<double>(Clock::now() - start_).count(); }

private:
    using Clock = std::chrono::steady_clock;
    std::chrono::milliseconds quiet_;
    Clock::time_point start_ = Clock::now();
    Clock::time_point last_{};
    bool shown_ = false;
};

}  // namespace ergbd::cli
