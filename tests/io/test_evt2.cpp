// The EVT 2.0 and EVT 2.1 decoders on words built by hand from the formats' documented layouts.

#include <gtest/gtest.h>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/raw/evt2.hpp"
#include "ergbd/io/raw/evt21.hpp"
#include "raw_builder.hpp"

namespace ergbd {
namespace {

using test::RawBuilder;

TEST(Evt2Decoder, EventsTakeTheirLowBitsFromTheWordAndHighBitsFromTimeHigh) {
    using namespace raw::evt2;
    RawBuilder b(test::kEvt2Header640);
    b.evt2_cd(1, 5, 6, 1);  // before any TIME_HIGH: skipped
    b.w32(kTimeHigh, 1000).evt2_cd(1, 639, 479, 63).evt2_cd(0, 0, 0, 2);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 2u);
    EXPECT_EQ(r.cd[0], (EventCD{639, 479, 1, 1000 * 64 + 63}));
    EXPECT_EQ(r.cd[1], (EventCD{0, 0, 0, 1000 * 64 + 2}));
    EXPECT_EQ(reader->stats().words_before_time_base, 1u);
}

TEST(Evt2Decoder, TimeHighWrapsAfter2To34Microseconds) {
    using namespace raw::evt2;
    RawBuilder b(test::kEvt2Header640);
    b.w32(kTimeHigh, kTimeHighMask).evt2_cd(1, 1, 1, 0);
    b.w32(kTimeHigh, 3).evt2_cd(1, 2, 2, 0);  // within 10 steps of zero after the maximum: a wrap
    b.w32(kTimeHigh, 2).evt2_cd(1, 3, 3, 0);  // one step back: not a wrap
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 3u);
    EXPECT_EQ(r.cd[0].t, std::int64_t{kTimeHighMask} * 64);
    EXPECT_EQ(r.cd[1].t, kTimeLoop + 3 * 64);
    EXPECT_EQ(r.cd[2].t, kTimeLoop + 2 * 64);
    EXPECT_EQ(reader->stats().time_high_loops, 1u);
}

TEST(Evt2Decoder, TriggerWordsCarryEdgeChannelAndTime) {
    using namespace raw::evt2;
    RawBuilder b(test::kEvt2Header640);
    b.w32(kTimeHigh, 7).w32(kExtTrigger, (12u << 22) | (17u << 8) | 1).w32(kExtTrigger, (50u << 22) | (17u << 8));
    const Recording r = b.read();
    ASSERT_EQ(r.triggers.size(), 2u);
    EXPECT_EQ(r.triggers[0], (EventExtTrigger{1, 7 * 64 + 12, 17}));
    EXPECT_EQ(r.triggers[1], (EventExtTrigger{0, 7 * 64 + 50, 17}));
}

TEST(Evt2Decoder, OthersContinuedAndUnknownWordsAreSkippedAndCounted) {
    using namespace raw::evt2;
    RawBuilder b(test::kEvt2Header640);
    b.w32(kTimeHigh, 0).w32(kOthers, 0x1ABCD).w32(kContinued, 0xFFFFFFF).w32(0x3, 0).w32(0xC, 1).evt2_cd(0, 9, 9, 9);
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    ASSERT_EQ(r.cd.size(), 1u);
    const ReaderStats stats = reader->stats();
    EXPECT_EQ(stats.unknown_words, 2u);
    const std::vector<std::pair<std::string, std::uint64_t>> expected{{"CD_OFF", 1},        {"unknown type 0x3", 1},
                                                                      {"EVT_TIME_HIGH", 1}, {"unknown type 0xc", 1},
                                                                      {"OTHERS", 1},        {"CONTINUED", 1}};
    EXPECT_EQ(stats.words_by_type, expected);
}

TEST(Evt2Decoder, EventOutsideTheGeometryStopsWithItsByteOffset) {
    using namespace raw::evt2;
    RawBuilder b(test::kEvt2Header640);
    const std::size_t header = b.bytes.size();
    b.w32(kTimeHigh, 0).evt2_cd(1, 100, 479, 0).evt2_cd(1, 100, 480, 0);
    auto reader = b.reader();
    EventBatch batch;
    ASSERT_TRUE(reader->read(batch));
    EXPECT_EQ(batch.cd.size(), 1u);
    try {
        reader->read(batch);
        FAIL() << "expected an InputError";
    } catch (const InputError& e) {
        EXPECT_EQ(e.byte_offset(), header + 8);
        EXPECT_NE(e.problem().find("y=480"), std::string::npos) << e.what();
    }
}

// EVT 2.1 as a little-endian u64: valid bits 0-31, y 32-42, x base 43-53, t[5:0] 54-59, type 60-63.
std::uint64_t evt21_word(std::uint64_t type, std::uint64_t high_payload, std::uint64_t low32) {
    return (type << 60) | (high_payload << 32) | low32;
}
std::uint64_t evt21_cd(unsigned p, unsigned x_base, unsigned y, unsigned t6, std::uint32_t valid) {
    return evt21_word(p, (std::uint64_t{t6} << 22) | (std::uint64_t{x_base} << 11) | y, valid);
}
std::uint64_t swap_halves(std::uint64_t w) {
    return (w >> 32) | (w << 32);
}

class Evt21Decoder : public ::testing::TestWithParam<bool> {};

TEST_P(Evt21Decoder, VectorsTriggersAndTimeInEitherByteOrder) {
    const bool legacy = GetParam();
    RawBuilder b(legacy ? "% evt 2.1\n% format EVT21;height=480;width=640\n% end\n"
                        : "% evt 2.1\n% format EVT21;height=480;width=640;endianness=little\n% end\n");
    auto put = [&](std::uint64_t w) { b.raw_u64(legacy ? swap_halves(w) : w); };
    put(evt21_cd(1, 10, 3, 0, 0xFFFF));                                 // before the first TIME_HIGH: skipped
    put(evt21_word(0x8, 100, 0));                                       // TIME_HIGH 100
    put(evt21_cd(1, 600, 7, 5, 0b1011));                                // x 600, 601, 603
    put(evt21_cd(0, 608, 479, 6, 0x80000000u));                         // x 639
    put(evt21_word(0xA, (std::uint64_t{9} << 22) | (3u << 8) | 1, 0));  // trigger id 3 rising
    put(evt21_word(0xE, 0x14, 0x12345));                                // OTHERS: skipped
    auto reader = b.reader();
    const Recording r = read_all(*reader);
    const std::int64_t base = 100 * 64;
    const std::vector<EventCD> expected{
        {600, 7, 1, base + 5}, {601, 7, 1, base + 5}, {603, 7, 1, base + 5}, {639, 479, 0, base + 6}};
    EXPECT_EQ(r.cd, expected);
    ASSERT_EQ(r.triggers.size(), 1u);
    EXPECT_EQ(r.triggers[0], (EventExtTrigger{1, base + 9, 3}));
    EXPECT_EQ(reader->stats().words_before_time_base, 1u);
}

TEST_P(Evt21Decoder, VectorPastTheSensorEdgeIsRefused) {
    const bool legacy = GetParam();
    RawBuilder b(legacy ? "% format EVT21;height=480;width=640\n"
                        : "% format EVT21;height=480;width=640;endianness=little\n");
    auto put = [&](std::uint64_t w) { b.raw_u64(legacy ? swap_halves(w) : w); };
    put(evt21_word(0x8, 0, 0));
    put(evt21_cd(1, 620, 0, 0, 1u << 20));  // x = 640
    EXPECT_THROW(b.read(), InputError);
}

INSTANTIATE_TEST_SUITE_P(ByteOrder, Evt21Decoder, ::testing::Values(true, false),
                         [](const auto& param_info) { return param_info.param ? "Legacy" : "Little"; });

}  // namespace
}  // namespace ergbd
