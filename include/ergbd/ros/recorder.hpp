#pragma once
// Recordings started and stopped while a run goes on (the viewer's Record button): a bag of the sensor's topics, or
// a RAW file (EVT 3.0) of the camera's events as they came, each a new file in one folder.
//
//     ergbd::ros::Recorder recorder("out/live", rig, {});   // a sink of ergbd::live::run
//     auto path = recorder.start("bag");                     // from any thread
//     recorder.stop();                                       // the file closed whole

#include <filesystem>
#include <memory>
#include <mutex>
#include <string>

#include "ergbd/io/writer.hpp"
#include "ergbd/ros/bag_outlet.hpp"
#include "ergbd/ros/topics_sink.hpp"

namespace ergbd::ros {

class Recorder final : public live::Sink {
public:
    /// `topics`: what a bag holds, but the tagged events (the reconstruction copies them only for a sink that wants
    /// them from the start, and a recorder is idle most of the time) and the temporal map.
    Recorder(std::filesystem::path dir, const rig::Rig& rig, TopicsOptions topics);
    ~Recorder() override;

    /// Starts "bag" or "raw" into a new file named after the time (recording_YYYYMMDD_HHMMSS.bag or .raw),
    /// stopping the one running first. Returns its path; throws std::invalid_argument for another format, FileError
    /// if the file cannot be created.
    std::filesystem::path start(const std::string& format);
    /// Closes the file being written, whole; returns its path (empty if none was).
    std::filesystem::path stop();
    /// The file being written, empty if none.
    [[nodiscard]] std::filesystem::path recording() const;

    [[nodiscard]] bool wants_events() const override { return true; }
    void take_events(const EventBatch& batch, std::chrono::steady_clock::time_point arrived) override;
    void take(const live::Output& output) override;
    void take_status(const live::Status& status) override;
    void finish(const live::RunReport& report) override;

private:
    std::filesystem::path stop_locked();

    std::filesystem::path dir_;
    rig::Rig rig_;
    TopicsOptions topics_options_;
    mutable std::mutex mutex_;
    std::filesystem::path path_;
    std::unique_ptr<EventWriter> raw_;
    std::unique_ptr<BagOutlet> bag_;
    std::unique_ptr<TopicsSink> topics_;
};

}  // namespace ergbd::ros
