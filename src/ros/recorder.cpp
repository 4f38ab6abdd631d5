#include "ergbd/ros/recorder.hpp"

#include <chrono>
#include <ctime>
#include <stdexcept>

#include <fmt/format.h>

#include "ergbd/live/pipeline.hpp"

namespace ergbd::ros {

Recorder::Recorder(std::filesystem::path dir, const rig::Rig& rig, TopicsOptions topics)
    : dir_(std::move(dir)), rig_(rig), topics_options_(std::move(topics)) {
    topics_options_.tagged = false;
    topics_options_.temporal = false;  // 1.2 MB of floats a frame: the viewer's, not a bag's
}

Recorder::~Recorder() {
    try {
        stop();
    } catch (...) {  // a destructor does not throw; finish() reports
    }
}

std::filesystem::path Recorder::start(const std::string& format) {
    if (format != "bag" && format != "raw") {
        throw std::invalid_argument("a recording is \"bag\" or \"raw\", not \"" + format + "\"");
    }
    const std::lock_guard lock(mutex_);
    stop_locked();
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char stamp[32];
    std::strftime(stamp, sizeof stamp, "%Y%m%d_%H%M%S", &utc);
    std::filesystem::create_directories(dir_);
    std::filesystem::path path = dir_ / fmt::format("recording_{}.{}", stamp, format);
    for (int n = 2; std::filesystem::exists(path); ++n)
        path = dir_ / fmt::format("recording_{}_{}.{}", stamp, n, format);
    if (format == "raw") {
        raw_ = open_writer(path, EventFormat::Evt3, {.geometry = {rig_.camera.width, rig_.camera.height}});
    } else {
        bag_ = std::make_unique<BagOutlet>(path);
        topics_ = std::make_unique<TopicsSink>(*bag_, rig_, topics_options_);
    }
    path_ = path;
    return path;
}

std::filesystem::path Recorder::stop() {
    const std::lock_guard lock(mutex_);
    return stop_locked();
}

std::filesystem::path Recorder::stop_locked() {
    std::filesystem::path done = std::exchange(path_, {});
    if (raw_) raw_->close();
    if (topics_) topics_->finish({});  // flushes the last event packet, closes the bag
    raw_.reset();
    topics_.reset();
    bag_.reset();
    return done;
}

std::filesystem::path Recorder::recording() const {
    const std::lock_guard lock(mutex_);
    return path_;
}

void Recorder::take_events(const EventBatch& batch, std::chrono::steady_clock::time_point arrived) {
    const std::lock_guard lock(mutex_);
    if (raw_) raw_->write(batch);
    if (topics_) topics_->take_events(batch, arrived);
}

void Recorder::take(const live::Output& output) {
    const std::lock_guard lock(mutex_);
    if (topics_) topics_->take(output);
}

void Recorder::take_status(const live::Status& status) {
    const std::lock_guard lock(mutex_);
    if (topics_) topics_->take_status(status);
}

void Recorder::finish(const live::RunReport& /*report*/) {
    stop();
}

}  // namespace ergbd::ros
