#include "ergbd/ros/bag_outlet.hpp"

#include <cmath>

#include <fmt/format.h>
#include <rosbag/bag.h>

#include "ergbd/io/errors.hpp"

namespace ergbd::ros {

BagOutlet::BagOutlet(std::filesystem::path path, BagOptions options) : path_(std::move(path)), options_(options) {
    open_part();
}

BagOutlet::~BagOutlet() {
    try {
        close();
    } catch (...) {  // close() is where errors are reported; a destructor must not throw
    }
}

void BagOutlet::open_part() {
    part_ = path_;
    if (options_.split_mb > 0) {
        part_.replace_filename(fmt::format("{}_{}{}", path_.stem().string(), parts_, path_.extension().string()));
    }
    active_ = part_;
    active_ += ".active";
    auto bag = std::make_unique<rosbag::Bag>();
    try {
        bag->open(active_.string(), rosbag::bagmode::Write);
        bag->setCompression(rosbag::compression::LZ4);
    } catch (const std::exception& e) {
        throw FileError(fmt::format("{}: cannot write the bag: {}", part_.string(), e.what()));
    }
    bag_ = std::move(bag);
    ++parts_;
    if (statics_) statics_(*bag_);
}

void BagOutlet::close_part() {
    try {
        bag_->close();
    } catch (const std::exception& e) {
        throw FileError(fmt::format("{}: cannot write the bag: {}", part_.string(), e.what()));
    }
    bag_.reset();
    std::error_code ec;
    std::filesystem::rename(active_, part_, ec);
    if (ec)
        throw FileError(fmt::format("{}: cannot rename {} to it: {}", part_.string(), active_.string(), ec.message()));
    written_.push_back(part_);
}

template <class M>
void BagOutlet::put(const std::string& topic, const ::ros::Time& stamp, const M& m) {
    const std::string name = topic.starts_with('/') ? topic : "/" + topic;
    auto message = std::make_shared<const M>(m);
    auto write = [name, stamp, message](rosbag::Bag& bag) { bag.write(name, stamp, *message); };
    const std::lock_guard lock(mutex_);
    if (closed_) return;
    if constexpr (std::is_same_v<M, msg::TFMessage>) statics_ = write;
    held_.emplace(stamp.toNSec(), std::move(write));
    newest_ns_ = std::max(newest_ns_, stamp.toNSec());
    write_due(false);
}

void BagOutlet::write_due(bool all) {
    const auto window = static_cast<std::uint64_t>(std::llround(1e9 * options_.reorder_s));
    while (!held_.empty() && (all || held_.begin()->first + window < newest_ns_)) {
        try {
            held_.begin()->second(*bag_);
        } catch (const std::exception& e) {
            throw FileError(fmt::format("{}: cannot write the bag: {}", part_.string(), e.what()));
        }
        held_.erase(held_.begin());
        ++messages_;
        if (options_.split_mb > 0 && static_cast<double>(bag_->getSize()) >= 1e6 * options_.split_mb) {
            close_part();
            open_part();
        }
    }
}

void BagOutlet::close() {
    const std::lock_guard lock(mutex_);
    if (closed_) return;
    closed_ = true;
    write_due(true);
    close_part();
}

std::vector<std::filesystem::path> BagOutlet::paths() const {
    const std::lock_guard lock(mutex_);
    return written_;
}

std::uint64_t BagOutlet::messages() const {
    const std::lock_guard lock(mutex_);
    return messages_;
}

}  // namespace ergbd::ros
