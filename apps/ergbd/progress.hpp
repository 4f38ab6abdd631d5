#pragma once
// A progress line on stderr for the tool's long jobs: shown once the job has run for a while, redrawn at most five
// times a second, ended with a newline if it was shown.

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
    void finish() {
        if (shown_) fmt::print(stderr, "\n");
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
