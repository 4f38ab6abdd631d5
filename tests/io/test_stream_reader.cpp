// Recordings still being made: a file followed while a writer appends to it in pieces that cut words anywhere, a
// pipe, a stop asked while waiting, and the live path's going on after a garbled word.

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include <gtest/gtest.h>

#include "ergbd/io/stream_reader.hpp"
#include "raw_builder.hpp"
#include "test_support.hpp"

namespace ergbd {
namespace {

class StreamReader : public test::ScratchDir {};

Recording read_everything(EventReader& reader) {
    Recording r;
    EventBatch batch;
    while (reader.read(batch)) {
        r.cd.insert(r.cd.end(), batch.cd.begin(), batch.cd.end());
        r.triggers.insert(r.triggers.end(), batch.triggers.begin(), batch.triggers.end());
    }
    return r;
}

// Writes `bytes` to `fd` in pieces of random size (cutting the header and the words anywhere), pausing between.
void write_in_pieces(int fd, const std::vector<std::uint8_t>& bytes, std::uint32_t seed) {
    std::mt19937 rng(seed);
    std::size_t at = 0;
    while (at < bytes.size()) {
        const std::size_t n = std::min<std::size_t>(bytes.size() - at, 1 + rng() % 300'000);
        ASSERT_EQ(::write(fd, bytes.data() + at, n), static_cast<ssize_t>(n));
        at += n;
        std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 8));
    }
}

void expect_same(const Recording& got, const Recording& whole) {
    ASSERT_EQ(got.cd.size(), whole.cd.size());
    EXPECT_TRUE(std::equal(got.cd.begin(), got.cd.end(), whole.cd.begin()));
    ASSERT_EQ(got.triggers.size(), whole.triggers.size());
    EXPECT_TRUE(std::equal(got.triggers.begin(), got.triggers.end(), whole.triggers.begin()));
}

TEST_F(StreamReader, AFileFollowedAsItGrowsGivesEveryEventOfTheFinishedFile) {
    for (const char* name : {"imx636_evt3_trigger.raw", "gen3_evt2_faery.raw"}) {
        SCOPED_TRACE(name);
        const auto bytes = test::read_bytes(test::real_data(name));
        const Recording whole = read_all(test::real_data(name));
        const auto file = path(std::string("growing_") + name);
        const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ASSERT_GE(fd, 0);
        // The file exists, empty, before the reader opens it; the header comes in pieces too.
        std::thread writer([&] { write_in_pieces(fd, bytes, 7); });
        StreamOptions o;
        o.idle_s = 0.5;
        auto reader = open_following_reader(file, o);
        const Recording got = read_everything(*reader);
        writer.join();
        ::close(fd);
        EXPECT_EQ(reader->info().geometry.width, whole.info.geometry.width);
        EXPECT_EQ(reader->info().format, whole.info.format);
        expect_same(got, whole);
        EXPECT_EQ(reader->stats().truncated_tail_bytes, 0u);
    }
}

TEST_F(StreamReader, APipeGivesEveryEventUntilItsWriterClosesIt) {
    const auto bytes = test::read_bytes(test::real_data("imx636_evt3_trigger.raw"));
    const Recording whole = read_all(test::real_data("imx636_evt3_trigger.raw"));
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    std::thread writer([&] {
        write_in_pieces(fds[1], bytes, 11);
        ::close(fds[1]);
    });
    auto reader = open_descriptor_reader(fds[0], "<pipe>");
    const Recording got = read_everything(*reader);
    writer.join();
    ::close(fds[0]);
    expect_same(got, whole);
}

TEST_F(StreamReader, AStopEndsTheWaitAndAWordCutByItIsNotAnError) {
    // Half the file and a part word, then the writer goes quiet: the reader waits (idle_s is long) until stopped.
    const auto bytes = test::read_bytes(test::real_data("gen3_evt2_faery.raw"));
    const Recording whole = read_all(test::real_data("gen3_evt2_faery.raw"));
    const std::size_t cut = whole.info.data_offset + 4 * 20'000 + 3;
    test::write_bytes(path("half.raw"), {bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)});
    std::atomic<bool> stop = false;
    StreamOptions o;
    o.idle_s = 60;
    o.stop = [&] { return stop.load(); };
    auto reader = open_following_reader(path("half.raw"), o);
    std::thread stopper([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        stop = true;
    });
    const auto t0 = std::chrono::steady_clock::now();
    const Recording got = read_everything(*reader);
    stopper.join();
    EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
    // The events of the 20,000 whole words: the file's own first events (a few of its words are time bases).
    ASSERT_LE(got.cd.size(), 20'000u);
    EXPECT_TRUE(std::equal(got.cd.begin(), got.cd.end(), whole.cd.begin()));
    EXPECT_GT(got.cd.size(), 19'000u);
}

TEST_F(StreamReader, TheLivePathReportsAGarbledWordWithItsOffsetAndGoesOn) {
    // EVT 2.0: two events, a word whose x is beyond the sensor, two more.
    test::RawBuilder raw(test::kEvt2Header640);
    raw.w32(8, 1)
        .evt2_cd(1, 10, 20, 1)
        .evt2_cd(0, 11, 21, 2)
        .evt2_cd(1, 2000, 5, 3)
        .evt2_cd(1, 12, 22, 4)
        .evt2_cd(1, 13, 23, 5);
    const std::uint64_t bad_offset = test::kEvt2Header640.size() + 3 * 4;
    // Offline: the word ends the reading, after the events before it.
    {
        auto reader = raw.reader();
        EventBatch batch;
        ASSERT_TRUE(reader->read(batch));
        EXPECT_EQ(batch.cd.size(), 2u);
        try {
            (void)reader->read(batch);
            FAIL() << "no error";
        } catch (const InputError& e) {
            EXPECT_EQ(e.byte_offset(), bad_offset);
        }
    }
    // Live: reported, skipped, and the events after it come.
    std::vector<InputError> reported;
    ReaderOptions o;
    o.on_bad_word = [&](const InputError& e) { reported.push_back(e); };
    auto reader = raw.reader(o);
    const Recording got = read_everything(*reader);
    ASSERT_EQ(got.cd.size(), 4u);
    EXPECT_EQ(got.cd[2].x, 12);
    EXPECT_EQ(got.cd[3].t, (1 << 6) + 5);
    ASSERT_EQ(reported.size(), 1u);
    EXPECT_EQ(reported[0].byte_offset(), bad_offset);
    EXPECT_NE(std::string(reported[0].what()).find("x=2000"), std::string::npos) << reported[0].what();
    EXPECT_EQ(reader->stats().skipped_words, 1u);
}

TEST_F(StreamReader, ACsvFileIsRefusedByName) {
    test::write_bytes(path("events.csv"),
                      {'x', ',', 'y', ',', 'p', ',', 't', '\n', '1', ',', '2', ',', '1', ',', '5', '\n'});
    StreamOptions o;
    o.idle_s = 0.1;
    try {
        (void)open_following_reader(path("events.csv"), o);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("CSV"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("events.csv"), std::string::npos) << e.what();
    }
}

TEST_F(StreamReader, AnAedat4RecordingIsRefusedByName) {
    StreamOptions o;
    o.idle_s = 0.1;
    try {
        (void)open_following_reader(test::real_data("dvxplorer_tonic.aedat4"), o);
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("AEDAT 4"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("not followed"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd
