#pragma once
// The topics into a ROS 1 bag (rosbag_storage: no master, no node): LZ4 chunks, messages in time order, indexed
// when closed, split into parts by size. A part is written as NAME.bag.active and renamed when it is complete and
// indexed, as `rosbag record` does: a run cut short leaves complete bags and, at worst, one .active file.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "ergbd/ros/topics_sink.hpp"

namespace rosbag {
class Bag;
}

namespace ergbd::ros {

struct BagOptions {
    /// Start a new part once this many MB are written (0: one bag). The parts are NAME_0.bag, NAME_1.bag, ...;
    /// each starts with the static transforms.
    double split_mb = 0;
    /// Messages are held this long (of their stamps) to be written in time order: the frames come a scan after
    /// their events.
    double reorder_s = 0.5;
};

class BagOutlet final : public OutletOf<BagOutlet> {
public:
    /// Creates the bag (or its first part); throws FileError naming the path if it cannot.
    BagOutlet(std::filesystem::path path, BagOptions options = {});
    ~BagOutlet() override;

    /// Writes what is held, indexes and closes the part; throws FileError if the disk refused.
    void close() override;

    /// The complete bags written so far.
    [[nodiscard]] std::vector<std::filesystem::path> paths() const;
    [[nodiscard]] std::uint64_t messages() const;

    /// Every message: held for the time order, then written.
    template <class M>
    void put(const std::string& topic, const ::ros::Time& stamp, const M& m);

private:
    void write_due(bool all);
    void open_part();
    void close_part();

    std::filesystem::path path_;
    BagOptions options_;
    mutable std::mutex mutex_;
    std::unique_ptr<rosbag::Bag> bag_;
    std::filesystem::path active_, part_;
    int parts_ = 0;
    std::vector<std::filesystem::path> written_;
    std::uint64_t messages_ = 0;
    // Messages held for the time order: by stamp, then arrival; each writes itself into the bag.
    std::multimap<std::uint64_t, std::function<void(rosbag::Bag&)>> held_;
    std::uint64_t newest_ns_ = 0;
    std::function<void(rosbag::Bag&)> statics_;  // repeated at the start of each part
    bool closed_ = false;
};

}  // namespace ergbd::ros
