#pragma once
// The tables of every sequence the projector may show, shared by the stages that read them (the tagger, the
// frames): each built once, when first asked for, since building one takes tens of milliseconds.

#include <memory>
#include <vector>

#include "ergbd/depth/lookup.hpp"

namespace ergbd::depth {

class Lookups {
public:
    /// Throws std::invalid_argument if `sequences` is empty or the range is not 0 < min < max.
    Lookups(const rig::Rig& rig, std::vector<pattern::Sequence> sequences, DepthRange range = {});

    /// The tables of sequences()[sequence].
    [[nodiscard]] const DepthLookup& get(int sequence);
    /// The tables of a sequence already asked for, else nullptr (never builds).
    [[nodiscard]] const DepthLookup* built(int sequence) const;

    [[nodiscard]] const rig::Rig& rig() const { return rig_; }
    [[nodiscard]] const std::vector<pattern::Sequence>& sequences() const { return sequences_; }
    [[nodiscard]] const DepthRange& range() const { return range_; }
    /// How long building the tables took so far (seconds).
    [[nodiscard]] double build_seconds() const { return build_seconds_; }

private:
    rig::Rig rig_;
    std::vector<pattern::Sequence> sequences_;
    DepthRange range_;
    std::vector<std::unique_ptr<DepthLookup>> tables_;
    double build_seconds_ = 0;
};

}  // namespace ergbd::depth
