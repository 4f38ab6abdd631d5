// The EVT 3.0 decoder on words built by hand from the format's documented layout.

#include <gtest/gtest.h>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/raw/evt3.hpp"
#include "raw_builder.hpp"

namespace ergbd {
namespace {

using namespace raw::evt3;
using test::RawBuilder;

TEST(Evt3Decoder, WordsBeforeTheFirstTimeHighAreSkipped) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kAddrY, 5).w16(kAddrX, (1 << 11) | 10);  // no time base yet: dropped
    b.w16(kTimeHigh, 2).w16(kTimeLow, 7).w16(kAddrY, 6).w16(kAddrX, 11);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 1u);
    EXPECT_EQ(r.cd[0], (EventCD{11, 6, 0, (2 << 12) + 7}));
    EXPECT_EQ(reader->stats().words_before_time_base, 2u);
}

TEST(Evt3Decoder, TimeHighResetsTimeLow) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 1).w16(kTimeLow, 100).w16(kAddrY, 1).w16(kAddrX, 3);
    b.w16(kTimeHigh, 2).w16(kAddrX, 4);  // no TIME_LOW after the new TIME_HIGH: low bits are 0
    const Recording r = b.read();
    ASSERT_EQ(r.cd.size(), 2u);
    EXPECT_EQ(r.cd[0].t, 4096 + 100);
    EXPECT_EQ(r.cd[1].t, 2 * 4096);
}

TEST(Evt3Decoder, VectorWordsEachStandOnTheirOwn) {
    // VECT_8 straight after VECT_BASE_X, then VECT_12: no VECT_12, VECT_12, VECT_8 triplet assumed (openeb #111).
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kTimeLow, 9).w16(kAddrY, 20);
    b.w16(kVectBaseX, (1 << 11) | 100).w16(kVect8, 0b1000'0001).w16(kVect12, 0b1000'0000'0011);
    const Recording r = b.read();
    const std::vector<EventCD> expected{
        {100, 20, 1, 9}, {107, 20, 1, 9}, {108, 20, 1, 9}, {109, 20, 1, 9}, {119, 20, 1, 9}};
    EXPECT_EQ(r.cd, expected);
}

TEST(Evt3Decoder, VectorPolarityComesFromTheBaseAndSingleEventsCarryTheirOwn) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kAddrY, 1).w16(kVectBaseX, 0 | 40).w16(kVect12, 1).w16(kAddrX, (1 << 11) | 2);
    const Recording r = b.read();
    ASSERT_EQ(r.cd.size(), 2u);
    EXPECT_EQ(r.cd[0], (EventCD{40, 1, 0, 0}));
    EXPECT_EQ(r.cd[1], (EventCD{2, 1, 1, 0}));
}

TEST(Evt3Decoder, TimeHighWrapsIntoTheNextLoop) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0xFFF).w16(kAddrY, 0).w16(kAddrX, 1);
    b.w16(kTimeHigh, 0x000).w16(kAddrX, 2);  // wrapped: + 2^24
    b.w16(kTimeHigh, 0x005).w16(kAddrX, 3);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 3u);
    EXPECT_EQ(r.cd[0].t, 0xFFF << 12);
    EXPECT_EQ(r.cd[1].t, kTimeLoop);
    EXPECT_EQ(r.cd[2].t, kTimeLoop + (5 << 12));
    EXPECT_EQ(reader->stats().time_high_loops, 1u);
}

TEST(Evt3Decoder, SmallTimeStepsBackAreNotWraps) {
    // Real data shows TIME_LOW (and TIME_HIGH) stepping back a little: decoders emit decreasing timestamps.
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 10).w16(kTimeLow, 50).w16(kAddrY, 0).w16(kAddrX, 1);
    b.w16(kTimeLow, 47).w16(kAddrX, 2);
    b.w16(kTimeHigh, 9).w16(kAddrX, 3);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 3u);
    EXPECT_EQ(r.cd[1].t, 10 * 4096 + 47);
    EXPECT_EQ(r.cd[2].t, 9 * 4096);
    EXPECT_EQ(reader->stats().time_high_loops, 0u);
}

TEST(Evt3Decoder, OthersContinuedImuAndUnknownWordsAreSkippedAndCounted) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kAddrY, 3);
    b.w16(kOthers, 0x123).w16(kContinued12, 0xFFF).w16(kContinued4, 0xF).w16(kImu, 0);
    b.w16(0x9, 0x999).w16(0xB, 0).w16(kAddrX, 7);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 1u);
    EXPECT_EQ(r.cd[0], (EventCD{7, 3, 0, 0}));
    const ReaderStats stats = reader->stats();
    EXPECT_EQ(stats.unknown_words, 2u);
    const std::vector<std::pair<std::string, std::uint64_t>> expected{
        {"EVT_ADDR_Y", 1},       {"EVT_ADDR_X", 1}, {"CONTINUED_4", 1}, {"EVT_TIME_HIGH", 1}, {"unknown type 0x9", 1},
        {"unknown type 0xb", 1}, {"IMU", 1},        {"OTHERS", 1},      {"CONTINUED_12", 1}};
    EXPECT_EQ(stats.words_by_type, expected);
}

TEST(Evt3Decoder, WordCountsStayExactInLongRunsOfOneType) {
    // More words of one type in a block than a small counter holds.
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0);
    for (int i = 0; i < 6000; ++i) b.w16(kTimeLow, static_cast<unsigned>(i % 4096));
    for (int i = 0; i < 9000; ++i) b.w16(kAddrY, static_cast<unsigned>(i % 480));
    auto reader = b.reader();
    read_all(*reader);
    const ReaderStats stats = reader->stats();
    const std::vector<std::pair<std::string, std::uint64_t>> expected{
        {"EVT_ADDR_Y", 9000}, {"EVT_TIME_LOW", 6000}, {"EVT_TIME_HIGH", 1}};
    EXPECT_EQ(stats.words_by_type, expected);
}

TEST(Evt3Decoder, EmRowsEmitNoCdEvents) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kEmAddrY, 3).w16(kAddrX, 7).w16(kVectBaseX, 0).w16(kVect12, 0xFFF);
    b.w16(kAddrY, 4).w16(kAddrX, 8);
    const Recording r = b.read();
    ASSERT_EQ(r.cd.size(), 1u);
    EXPECT_EQ(r.cd[0], (EventCD{8, 4, 0, 0}));
}

TEST(Evt3Decoder, TriggerWordsCarryEdgeAndChannel) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 1).w16(kTimeLow, 2).w16(kExtTrigger, (5 << 8) | 1).w16(kTimeLow, 237).w16(kExtTrigger, 5 << 8);
    const Recording r = b.read();
    ASSERT_EQ(r.triggers.size(), 2u);
    EXPECT_EQ(r.triggers[0], (EventExtTrigger{1, 4096 + 2, 5}));
    EXPECT_EQ(r.triggers[1], (EventExtTrigger{0, 4096 + 237, 5}));
}

TEST(Evt3Decoder, EventOutsideTheGeometryStopsWithItsByteOffset) {
    RawBuilder b(test::kEvt3Header640);
    const std::size_t header = b.bytes.size();
    b.w16(kTimeHigh, 0).w16(kAddrY, 10).w16(kAddrX, 639).w16(kAddrX, 640).w16(kAddrX, 5);
    auto reader = b.reader();
    EventBatch batch;
    ASSERT_TRUE(reader->read(batch));
    ASSERT_EQ(batch.cd.size(), 1u);  // the event before the problem is kept
    EXPECT_EQ(batch.cd[0].x, 639);
    try {
        reader->read(batch);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.byte_offset(), header + 6);
        EXPECT_NE(e.problem().find("x=640"), std::string::npos) << e.what();
        EXPECT_NE(e.problem().find("640x480"), std::string::npos) << e.what();
    }
    EXPECT_FALSE(reader->read(batch));  // and then the stream is over
}

TEST(Evt3Decoder, VectorReachingPastTheSensorEdgeIsRefused) {
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kAddrY, 0).w16(kVectBaseX, 630).w16(kVect12, 1 << 10);  // x = 640
    EXPECT_THROW(b.read(), InputError);
}

TEST(Evt3Decoder, EmptyVectorBeyondTheEdgeIsNoEvent) {
    // A base past the sensor with no valid bits emits nothing, so it is not an error.
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kAddrY, 0).w16(kVectBaseX, 700).w16(kVect12, 0).w16(kAddrX, 3);
    const Recording r = b.read();
    ASSERT_EQ(r.cd.size(), 1u);
    EXPECT_EQ(r.cd[0].x, 3);
}

TEST(Evt3Decoder, RowsAndColumnsBeyondTheSensorWithoutEventsAreNotErrors) {
    // A row word beyond the sensor with no event on it, and an EM row with a column beyond it (EM events are not
    // decoded): neither emits a CD event outside the sensor, so decoding goes on.
    RawBuilder b(test::kEvt3Header640);
    b.w16(kTimeHigh, 0).w16(kAddrY, 500).w16(kEmAddrY, 3).w16(kAddrX, 900);
    b.w16(kAddrY, 3).w16(kAddrX, 5).w16(kAddrY, 479).w16(kAddrX, 639);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    const std::vector<EventCD> expected{{5, 3, 0, 0}, {639, 479, 0, 0}};
    EXPECT_EQ(r.cd, expected);
    std::uint64_t addr_x = 0;
    for (const auto& [name, n] : reader->stats().words_by_type) addr_x += name == "EVT_ADDR_X" ? n : 0;
    EXPECT_EQ(addr_x, 3u);  // counted once each, though the block was decoded twice
}

TEST(Evt3Decoder, RowBeyondTheSensorSetInOneChunkIsCaughtInTheNext) {
    // Found by fuzzing: a row word beyond the sensor at the end of one decode call, its events in the next.
    RawBuilder b(test::kEvt3Header640);
    const std::size_t header = b.bytes.size();
    b.w16(kTimeHigh, 0).w16(kAddrY, 1944).w16(kVectBaseX, 4).w16(kVect12, 1).w16(kAddrX, 5);
    const std::vector<std::uint8_t> data(b.bytes.begin() + static_cast<std::ptrdiff_t>(header), b.bytes.end());
    for (const std::size_t split : {std::size_t{4}, std::size_t{6}}) {
        raw::evt3::Decoder decoder({640, 480});
        std::vector<EventCD> cd(64);
        std::vector<EventExtTrigger> triggers;
        raw::DecodeTarget target{cd.data(), cd.size(), 0, &triggers};
        const std::size_t used = decoder.decode(std::span(data).first(split), target);
        EXPECT_EQ(used, split);
        decoder.decode(std::span(data).subspan(split), target);
        EXPECT_EQ(target.cd_count, 0u);
        ASSERT_TRUE(decoder.problem());
        EXPECT_EQ(decoder.problem()->byte_offset, 6u);  // the VECT_12 word
    }
}

TEST(Evt3Decoder, ProblemDeepInALargeRecordingKeepsEverythingBefore) {
    // Many blocks of good words, then one event outside the sensor: its exact offset, and every event before it.
    RawBuilder b(test::kEvt3Header640);
    const std::size_t header = b.bytes.size();
    b.w16(kTimeHigh, 0).w16(kAddrY, 7);
    const int good = 200'000;
    for (int i = 0; i < good; ++i) b.w16(kAddrX, static_cast<unsigned>(i % 640));
    b.w16(kVectBaseX, 630).w16(kVect12, 0b11).w16(kVect12, 1u << 11);  // 630, 631, then 653: outside
    auto reader = b.reader();
    std::size_t events = 0;
    EventBatch batch;
    try {
        while (reader->read(batch)) events += batch.cd.size();
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.byte_offset(), header + 2 * (2 + good + 2));
    }
    EXPECT_EQ(events, static_cast<std::size_t>(good) + 2);
}

}  // namespace
}  // namespace ergbd
