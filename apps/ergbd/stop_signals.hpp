#pragma once
// Ctrl-C for the commands that run until stopped (run, view): the first SIGINT or SIGTERM asks them to stop (the
// work in hand finished, every file closed); a second ends the program at once (the files written whole so far
// stay whole).

namespace ergbd::cli {

class StopSignals {
public:
    StopSignals();   ///< catches SIGINT and SIGTERM
    ~StopSignals();  ///< back to the defaults
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;
    /// Whether a signal asked to stop.
    [[nodiscard]] static bool requested();
};

}  // namespace ergbd::cli
