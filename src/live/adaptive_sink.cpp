#include "ergbd/live/adaptive_sink.hpp"

namespace ergbd::live {

AdaptiveSink::AdaptiveSink(adapt::Policy policy, double power, bool colour_wanted, double bus_capacity_ev_per_s,
                           std::function<void(const adapt::Decision&)> on_switch)
    : controller_(std::move(policy)),
      meter_(10, bus_capacity_ev_per_s),
      power_(power),
      colour_wanted_(colour_wanted),
      on_switch_(std::move(on_switch)) {}

void AdaptiveSink::take(const Output& output) {
    for (const frames::Frame& f : output.frames) {
        if (f.depth.empty()) continue;
        adapt::ScanStats s = meter_.measure(f);
        s.power = power_;
        s.colour_wanted = colour_wanted_;
        const adapt::Decision d = controller_.decide(s);
        ++decided_;
        if (!d.switched()) continue;
        ++switches_;
        {
            const std::lock_guard lock(mutex_);
            latest_ = d.text();
        }
        if (on_switch_) on_switch_(d);
    }
}

std::string AdaptiveSink::latest() const {
    const std::lock_guard lock(mutex_);
    return latest_;
}

void AdaptiveSink::finish(const RunReport& /*report*/) {}

}  // namespace ergbd::live
