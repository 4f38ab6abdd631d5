// The live runtime against a batch reconstruction of the same finished recording: a replay at full speed and at
// its own pace, a file followed while a writer appends to it at the recording's pace, a pipe, a garbled stretch in
// a growing file, scans dropped behind a slow sink with every event accounted for, and a stop.

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <numeric>
#include <set>
#include <thread>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/live/folder_sink.hpp"
#include "ergbd/live/pipeline.hpp"
#include "ergbd/sim/output.hpp"
#include "test_support.hpp"

namespace ergbd::live {
namespace {

using Clock = std::chrono::steady_clock;

// Keeps every frame handed over (their images are shared, not copied: the reconstruction makes new ones).
class CollectingSink final : public Sink {
public:
    std::chrono::milliseconds delay{0};  // per hand-over with frames: a slow sink
    std::vector<frames::Frame> frames;
    bool finished = false;
    void take(const Output& output) override {
        if (!output.frames.empty()) std::this_thread::sleep_for(delay);
        frames.insert(frames.end(), output.frames.begin(), output.frames.end());
    }
    void finish(const RunReport&) override { finished = true; }
};

// 0.1 s of the default scene (M3L45, seven scans) written as a camera writes it, and its frames reconstructed in
// one batch pass by the Reconstructor, as a real rig would: every named sequence, the calibrated rig.
class Live : public test::ScratchDir {
protected:
    static void SetUpTestSuite() {
        dir_ = std::filesystem::temp_directory_path() / fmt::format("ergbd_live_{}", ::getpid());
        sim::SimulationOptions o;
        o.duration_s = 0.1;
        recording_ = sim::simulate_to_directory(sim::builtin_scene("duck"), rig::default_rig(),
                                                pattern::make_sequence(pattern::parse_sequence_name("M3L45")), o, dir_)
                         .recording;
        reconstruct::Reconstructor rec(test::calibrated_rig(), test::every_sequence());
        auto reader = open_reader(recording_);
        EventBatch batch;
        while (reader->read(batch)) {
            events_ += batch.cd.size();
            rec.push(batch);
            for (auto& f : rec.take_frames()) reference_.push_back(std::move(f));
        }
        rec.finish();
        for (auto& f : rec.take_frames()) reference_.push_back(std::move(f));
        bytes_ = test::read_bytes(recording_);
    }
    static void TearDownTestSuite() { std::filesystem::remove_all(dir_); }

    static RunReport run_into(Source& source, CollectingSink& sink, RunOptions options = {}) {
        return run(source, test::calibrated_rig(), test::every_sequence(), {&sink}, options);
    }
    static const frames::Frame& reference_of(std::int64_t scan) {
        const auto f = std::find_if(reference_.begin(), reference_.end(),
                                    [&](const frames::Frame& r) { return r.last_scan == scan; });
        EXPECT_NE(f, reference_.end()) << scan;
        return *f;
    }
    static void expect_same_frame(const frames::Frame& a, const frames::Frame& b) {
        EXPECT_EQ(a.first_scan, b.first_scan);
        EXPECT_EQ(a.last_scan, b.last_scan);
        EXPECT_EQ(a.start, b.start);
        EXPECT_EQ(a.end, b.end);
        ASSERT_EQ(a.depth.size(), b.depth.size());
        EXPECT_EQ(cv::countNonZero(a.depth != b.depth), 0) << "scan " << a.last_scan;
        EXPECT_EQ(cv::norm(a.colour, b.colour, cv::NORM_INF), 0.0) << "scan " << a.last_scan;
    }
    static void expect_reference_frames(const std::vector<frames::Frame>& frames) {
        ASSERT_EQ(frames.size(), reference_.size());
        for (std::size_t i = 0; i < frames.size(); ++i) expect_same_frame(frames[i], reference_[i]);
    }
    static void expect_every_event_counted(const RunReport& r) {
        EXPECT_EQ(r.events, events_);
        EXPECT_EQ(std::accumulate(r.outcomes.begin(), r.outcomes.end(), std::uint64_t{0}), r.events);
    }
    // Writes the recording to `fd` at its own pace: each piece when the events in it have happened.
    static void write_at_pace(int fd, const std::vector<std::uint8_t>& bytes) {
        const std::size_t pieces = 50;
        const auto start = Clock::now();
        for (std::size_t k = 0; k < pieces; ++k) {
            const std::size_t a = bytes.size() * k / pieces, b = bytes.size() * (k + 1) / pieces;
            ASSERT_EQ(::write(fd, bytes.data() + a, b - a), static_cast<ssize_t>(b - a));
            std::this_thread::sleep_until(start + std::chrono::milliseconds(2 * (k + 1)));
        }
    }

    static inline std::filesystem::path dir_, recording_;
    static inline std::vector<frames::Frame> reference_;
    static inline std::vector<std::uint8_t> bytes_;
    static inline std::uint64_t events_ = 0;
};

TEST_F(Live, AReplayAtFullSpeedGivesTheBatchReconstructionsFramesAndCountsEveryEvent) {
    ASSERT_GE(reference_.size(), 6u);
    auto source = replay_source(recording_, {.speed = 1, .max_speed = true});
    EXPECT_FALSE(source->paced());
    CollectingSink sink;
    const RunReport r = run_into(*source, sink);
    expect_reference_frames(sink.frames);
    expect_every_event_counted(r);
    EXPECT_EQ(r.scans_dropped, 0u);
    EXPECT_TRUE(sink.finished);
    EXPECT_FALSE(r.stopped);
}

TEST_F(Live, AReplayAtItsOwnPaceTakesItsTimeAndKeepsEveryScanWhenItKeepsUp) {
    // A tenth of the speed: the reconstruction keeps up even on a loaded machine once the first scans' latency
    // estimate and tables are done (a stall a loaded machine may stretch: a second is allowed to catch up), so no
    // scan is dropped; the replay cannot end before its events' time (divided by the speed) has passed.
    auto source = replay_source(recording_, {.speed = 0.1});
    EXPECT_TRUE(source->paced());
    CollectingSink sink;
    RunOptions options;
    options.catch_up_ms = 1000;
    const auto t0 = Clock::now();
    const RunReport r = run_into(*source, sink, options);
    EXPECT_GE(Clock::now() - t0, std::chrono::microseconds(10 * (r.last_t - r.first_t)));
    expect_reference_frames(sink.frames);
    expect_every_event_counted(r);
    EXPECT_EQ(r.scans_dropped, 0u);
    EXPECT_TRUE(r.paced);
    EXPECT_GT(r.scan_latency_p50_ms, 0.0);
}

TEST_F(Live, AFileFollowedWhileItIsWrittenGivesEveryScanOfTheFinishedFile) {
    const auto file = path("growing.raw");
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ASSERT_GE(fd, 0);
    std::thread writer([&] { write_at_pace(fd, bytes_); });
    StreamOptions stream;
    stream.idle_s = 0.5;
    auto source = follow_source(file, stream);
    EXPECT_TRUE(source->paced());
    CollectingSink sink;
    RunOptions options;
    options.keep_every_scan = true;  // a loaded test machine may be slower than the writer
    const RunReport r = run_into(*source, sink, options);
    writer.join();
    ::close(fd);
    expect_reference_frames(sink.frames);
    expect_every_event_counted(r);
    EXPECT_EQ(r.bad_words, 0u);
}

TEST_F(Live, APipeGivesEveryScan) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    std::thread writer([&] {
        write_at_pace(fds[1], bytes_);
        ::close(fds[1]);
    });
    auto source = descriptor_source(fds[0], "<pipe>");
    CollectingSink sink;
    RunOptions options;
    options.keep_every_scan = true;
    const RunReport r = run_into(*source, sink, options);
    writer.join();
    ::close(fds[0]);
    expect_reference_frames(sink.frames);
    expect_every_event_counted(r);
}

TEST_F(Live, AGarbledStretchInAGrowingFileIsReportedWithItsOffsetAndTheRunGoesOn) {
    // Sixteen EVT 2.0 CD words at x = 2000 (beyond the 640 columns) inserted between two words half-way: each is
    // reported and skipped, and every real event still comes.
    const Recording whole = read_all(recording_);
    const std::size_t at = whole.info.data_offset + (bytes_.size() - whole.info.data_offset) / 8 * 4;
    std::vector<std::uint8_t> garbled(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(at));
    for (int k = 0; k < 16; ++k) test::append(garbled, std::uint32_t{(1u << 28) | (2000u << 11) | 5u});
    garbled.insert(garbled.end(), bytes_.begin() + static_cast<std::ptrdiff_t>(at), bytes_.end());
    test::write_bytes(path("garbled.raw"), garbled);
    StreamOptions stream;
    stream.idle_s = 0.2;
    auto source = follow_source(path("garbled.raw"), stream);
    CollectingSink sink;
    RunOptions options;
    options.keep_every_scan = true;
    const RunReport r = run_into(*source, sink, options);
    EXPECT_EQ(r.bad_words, 16u);
    EXPECT_NE(r.last_bad_word.find(fmt::format("byte {}", at + 15 * 4)), std::string::npos) << r.last_bad_word;
    EXPECT_NE(r.last_bad_word.find("x=2000"), std::string::npos) << r.last_bad_word;
    expect_reference_frames(sink.frames);
    expect_every_event_counted(r);
}

TEST_F(Live, ASlowSinkGetsWholeScansDroppedAndEveryEventIsAccountedFor) {
    // Each hand-over with a frame takes the sink 60 ms, a scan 25 ms at half speed, and only one hand-over waits:
    // the reconstruction falls behind the replay's clock and drops the scans that begin meanwhile.
    auto source = replay_source(recording_, {.speed = 0.5});
    CollectingSink sink;
    sink.delay = std::chrono::milliseconds(60);
    RunOptions options;
    options.queued_outputs = 1;
    options.max_lag_ms = 10;
    options.catch_up_ms = 20;
    const RunReport r = run_into(*source, sink, options);
    expect_every_event_counted(r);
    ASSERT_GT(r.scans_dropped, 0u);
    EXPECT_GT(r.outcomes[static_cast<std::size_t>(tag::Outcome::DroppedScan)], 0u);
    EXPECT_EQ(sink.frames.size() + r.scans_dropped, r.sequencer.scans);
    // The scans kept are whole: each frame is the batch reconstruction's frame of that scan.
    for (const frames::Frame& f : sink.frames) expect_same_frame(f, reference_of(f.last_scan));
}

TEST_F(Live, AStopEndsTheRunWithTheFramesSoFarAndEveryFileWritten) {
    // A tenth of the speed: 1 s for the recording; stopped after 0.5 s, when the latency has been estimated from the
    // first scans as the batch pass estimated it.
    auto source = replay_source(recording_, {.speed = 0.1});
    CollectingSink sink;
    FolderSink folder(path("stopped"), {});
    RunOptions options;
    const auto t0 = Clock::now();
    options.stop = [&] { return Clock::now() - t0 > std::chrono::milliseconds(500); };
    const RunReport r = run(*source, test::calibrated_rig(), test::every_sequence(), {&sink, &folder}, options);
    EXPECT_TRUE(r.stopped);
    EXPECT_LT(r.events, events_);
    EXPECT_EQ(std::accumulate(r.outcomes.begin(), r.outcomes.end(), std::uint64_t{0}), r.events);
    ASSERT_GE(sink.frames.size(), 3u);
    for (std::size_t i = 0; i + 1 < sink.frames.size(); ++i) expect_same_frame(sink.frames[i], reference_[i]);
    // The folder holds the last complete frame and a summary that says it stopped.
    std::ifstream in(path("stopped") / kSummaryFile);
    const auto summary = nlohmann::json::parse(in);
    EXPECT_TRUE(summary["stopped"].get<bool>());
    EXPECT_EQ(summary["events"].get<std::uint64_t>(), r.events);
    EXPECT_TRUE(std::filesystem::exists(path("stopped") / "depth.png"));
}

class Folder : public test::ScratchDir {};

TEST_F(Folder, ItsColourIsEachPixelsLatestAndEachFramesFilesKeepTheirOwn) {
    // Two 2 x 1 frames: the first colours the left pixel red, the second only the right one blue.
    const auto frame = [](std::int64_t scan, cv::Point at, cv::Vec3f rgb) {
        frames::Frame f;
        f.first_scan = f.last_scan = scan;
        f.end = 1000 * (scan + 1);
        f.depth = cv::Mat(1, 2, CV_32F, cv::Scalar(700));
        f.points = cv::Mat(1, 2, CV_32FC3, cv::Scalar(0, 0, 700));
        f.colour = cv::Mat(1, 2, CV_32FC3, cv::Scalar::all(-1));
        f.temporal = cv::Mat(1, 2, CV_32F, cv::Scalar(-1));
        f.colour.at<cv::Vec3f>(at) = rgb;
        return f;
    };
    FolderSink folder(dir_, {.every_frame = true});
    Output out;
    out.frames = {frame(0, {0, 0}, {1, 0, 0}), frame(1, {1, 0}, {0, 0, 1})};
    folder.take(out);
    folder.finish(RunReport{});
    const cv::Mat top = cv::imread((dir_ / "colour.png").string(), cv::IMREAD_COLOR);  // BGR
    ASSERT_EQ(top.size(), cv::Size(2, 1));
    EXPECT_EQ(top.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 255));
    EXPECT_EQ(top.at<cv::Vec3b>(0, 1), cv::Vec3b(255, 0, 0));
    const cv::Mat own = cv::imread((dir_ / kEveryFrameFolder / "scan_00001_colour.png").string(), cv::IMREAD_COLOR);
    EXPECT_EQ(own.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));  // the frame itself coloured only the right pixel
    EXPECT_EQ(own.at<cv::Vec3b>(0, 1), cv::Vec3b(255, 0, 0));
    EXPECT_TRUE(std::filesystem::exists(dir_ / kColourAgeFile));
}

TEST_F(Live, AReplayedFilesErrorComesOutOfTheRunOnceEveryThreadHasStopped) {
    // Cut in the middle of a word: the reader's error, thrown on the source's thread, is the run's, and no sink is
    // finished (its files would look done).
    test::write_bytes(path("cut.raw"),
                      {bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(bytes_.size() / 2 + 1)});
    auto source = replay_source(path("cut.raw"), {.speed = 1, .max_speed = true});
    CollectingSink sink;
    try {
        (void)run_into(*source, sink);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(sink.finished);
}

TEST_F(Live, ASensorOfAnotherSizeThanTheRigsCameraIsRefused) {
    auto source = replay_source(test::real_data("gen41_evt3_expelliarmus.raw"), {.speed = 1, .max_speed = true});
    CollectingSink sink;
    try {
        (void)run_into(*source, sink);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("the rig's camera is 640x480"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::live
