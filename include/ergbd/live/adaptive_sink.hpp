#pragma once
// The adaptive controller on a live run: each frame measured (adapt::ScanMeter), and the
// policy's decision for the next scan made with its reason; each switch goes to `on_switch` (the twin's projector
// follows it, a real one is switched by `ergbd projector switch`), and the latest is kept for the status.

#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>

#include "ergbd/adapt/controller.hpp"
#include "ergbd/adapt/scan_meter.hpp"
#include "ergbd/live/pipeline.hpp"

namespace ergbd::live {

class AdaptiveSink final : public Sink {
public:
    /// `power`, `colour_wanted`: what the rig is told (ScanStats); `bus_capacity_ev_per_s`: the readout's, for the
    /// bus load; `on_switch`: called with each decision that switches, on the sinks' thread.
    AdaptiveSink(adapt::Policy policy, double power = 1, bool colour_wanted = true, double bus_capacity_ev_per_s = 50e6,
                 std::function<void(const adapt::Decision&)> on_switch = {});
    void take(const Output& output) override;
    void finish(const RunReport& report) override;
    /// The decisions made (one a frame) and the switches among them; a run of any length keeps only counts.
    [[nodiscard]] std::uint64_t decided() const { return decided_; }
    [[nodiscard]] std::uint64_t switches() const { return switches_; }
    /// From any thread: the latest switch's text ("scan 412: M3L45 -> M3L23: fast motion: motion_mm 38 > 20"),
    /// empty before the first.
    [[nodiscard]] std::string latest() const;

private:
    adapt::Controller controller_;
    adapt::ScanMeter meter_;
    double power_;
    bool colour_wanted_;
    std::function<void(const adapt::Decision&)> on_switch_;
    std::uint64_t decided_ = 0, switches_ = 0;
    mutable std::mutex mutex_;
    std::string latest_;
};

}  // namespace ergbd::live
