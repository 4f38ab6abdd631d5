#include "ergbd/depth/lookups.hpp"

#include <chrono>
#include <stdexcept>

namespace ergbd::depth {

Lookups::Lookups(const rig::Rig& rig, std::vector<pattern::Sequence> sequences, DepthRange range)
    : rig_(rig), sequences_(std::move(sequences)), range_(range), tables_(sequences_.size()) {
    if (sequences_.empty()) throw std::invalid_argument("depth tables: no sequence");
    if (!(range.min_mm > 0 && range.max_mm > range.min_mm)) {
        throw std::invalid_argument("depth range: expected 0 < min < max (mm)");
    }
}

const DepthLookup& Lookups::get(int sequence) {
    auto& table = tables_.at(static_cast<std::size_t>(sequence));
    if (!table) {
        const auto start = std::chrono::steady_clock::now();
        table = std::make_unique<DepthLookup>(rig_, sequences_[static_cast<std::size_t>(sequence)], range_);
        build_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    return *table;
}

const DepthLookup* Lookups::built(int sequence) const {
    return tables_.at(static_cast<std::size_t>(sequence)).get();
}

}  // namespace ergbd::depth
