// The real recordings in ../shared/data/real against the reference values in their README, exactly, and against
// what the formats guarantee where there are no reference values.

#include <algorithm>
#include <numeric>

#include <gtest/gtest.h>

#include "ergbd/io/reader.hpp"
#include "test_support.hpp"

namespace ergbd {
namespace {

using test::real_data;

struct Sums {
    std::uint64_t x = 0, y = 0;
    std::int64_t t = 0;
    std::uint64_t on = 0;
};

Sums sums(const std::vector<EventCD>& cd) {
    Sums s;
    for (const auto& e : cd) {
        s.x += e.x;
        s.y += e.y;
        s.t += e.t;
        s.on += e.p == 1 ? 1 : 0;
    }
    return s;
}

std::uint64_t words_of(const ReaderStats& s, const std::string& type) {
    for (const auto& [name, n] : s.words_by_type) {
        if (name == type) return n;
    }
    return 0;
}

bool within(const std::vector<EventCD>& cd, Geometry g) {
    return std::all_of(cd.begin(), cd.end(), [g](const EventCD& e) { return g.contains(e.x, e.y); });
}

TEST(RealRecordings, Gen3Evt2FaeryMatchesReferenceValues) {
    auto reader = open_reader(real_data("gen3_evt2_faery.raw"));
    const Recording r = read_all(*reader);
    EXPECT_EQ(r.info.format, EventFormat::Evt2);
    EXPECT_EQ(r.info.geometry, (Geometry{640, 480}));
    ASSERT_EQ(r.cd.size(), 521'252u);
    const Sums s = sums(r.cd);
    EXPECT_EQ(s.on, 185'861u);
    EXPECT_EQ(r.cd.size() - s.on, 335'391u);
    EXPECT_TRUE(r.triggers.empty());
    EXPECT_EQ(words_of(reader->stats(), "EVT_TIME_HIGH"), 5'992u);
    EXPECT_EQ(r.cd[0], (EventCD{35, 443, 1, 913716224}));
    EXPECT_EQ(r.cd[1], (EventCD{36, 443, 1, 913716224}));
    EXPECT_EQ(r.cd[2], (EventCD{74, 443, 1, 913716224}));
    EXPECT_EQ(r.cd.back(), (EventCD{12, 471, 0, 913812095}));
    EXPECT_TRUE(std::is_sorted(r.cd.begin(), r.cd.end(), [](auto& a, auto& b) { return a.t < b.t; }));
    EXPECT_EQ(s.x, 128'979'953u);
    EXPECT_EQ(s.y, 216'346'680u);
    EXPECT_EQ(s.t, 476'298'094'656'969);
}

TEST(RealRecordings, Imx636Evt3TriggerMatchesReferenceValues) {
    const Recording r = read_all(real_data("imx636_evt3_trigger.raw"));
    EXPECT_EQ(r.info.format, EventFormat::Evt3);
    EXPECT_EQ(r.info.geometry, (Geometry{1280, 720}));
    ASSERT_EQ(r.cd.size(), 82'469u);
    const Sums s = sums(r.cd);
    EXPECT_EQ(s.on, 41'439u);
    EXPECT_EQ(s.x, 42'078'718u);
    EXPECT_EQ(s.y, 31'656'267u);
    EXPECT_EQ(s.t, 1'222'326'831'810);
    EXPECT_EQ(r.cd.front(), (EventCD{354, 604, 1, 14224870}));
    EXPECT_EQ(r.cd.back(), (EventCD{15, 157, 0, 15476187}));
    ASSERT_EQ(r.triggers.size(), 2u);
    EXPECT_EQ(r.triggers[0], (EventExtTrigger{0, 14547491, 0}));
    EXPECT_EQ(r.triggers[1], (EventExtTrigger{1, 14549491, 0}));
}

TEST(RealRecordings, Imx636SkipsOthersAndContinuedWords) {
    auto reader = open_reader(real_data("imx636_evt3_trigger.raw"));
    read_all(*reader);
    const ReaderStats s = reader->stats();
    EXPECT_GT(words_of(s, "OTHERS"), 0u);
    EXPECT_GT(words_of(s, "CONTINUED_12"), 0u);
    EXPECT_GT(words_of(s, "CONTINUED_4"), 0u);
    EXPECT_EQ(words_of(s, "EXT_TRIGGER"), 2u);
    EXPECT_EQ(s.unknown_words, 0u);
}

// No reference values for these: check what the formats guarantee.
TEST(RealRecordings, Gen3Evt2ExpelliarmusIsConsistent) {
    auto reader = open_reader(real_data("gen3_evt2_expelliarmus.raw"));
    const Recording r = read_all(*reader);
    EXPECT_EQ(r.info.geometry, (Geometry{640, 480}));  // from plugin hal_plugin_gen3_fx3: no geometry line
    EXPECT_TRUE(within(r.cd, r.info.geometry));
    const ReaderStats s = reader->stats();
    // EVT2 carries one event per CD word: the counts by polarity are the counts of the two word types.
    EXPECT_EQ(sums(r.cd).on, words_of(s, "CD_ON"));
    EXPECT_EQ(r.cd.size() - sums(r.cd).on, words_of(s, "CD_OFF"));
    // Every word is 4 bytes, and every word was counted.
    std::uint64_t words = 0;
    for (const auto& [name, n] : s.words_by_type) words += n;
    EXPECT_EQ(words * 4, r.info.size_bytes - r.info.data_offset);
    EXPECT_TRUE(std::is_sorted(r.cd.begin(), r.cd.end(), [](auto& a, auto& b) { return a.t < b.t; }));
    EXPECT_TRUE(r.triggers.empty());
}

TEST(RealRecordings, Gen41Evt3ExpelliarmusIsConsistent) {
    auto reader = open_reader(real_data("gen41_evt3_expelliarmus.raw"));
    const Recording r = read_all(*reader);
    EXPECT_EQ(r.info.format, EventFormat::Evt3);
    EXPECT_EQ(r.info.geometry, (Geometry{1280, 720}));  // from plugin hal_plugin_gen41_evk3
    EXPECT_TRUE(within(r.cd, r.info.geometry));
    const ReaderStats s = reader->stats();
    EXPECT_GT(words_of(s, "VECT_12"), 0u);
    EXPECT_GT(words_of(s, "VECT_8"), 0u);
    std::uint64_t words = 0;
    for (const auto& [name, n] : s.words_by_type) words += n;
    EXPECT_EQ(words * 2, r.info.size_bytes - r.info.data_offset);
    // Within one TIME_HIGH period (4096 us) times may step back a little; never by more than a period.
    for (std::size_t i = 1; i < r.cd.size(); ++i) ASSERT_GT(r.cd[i].t, r.cd[i - 1].t - 4096) << i;
    EXPECT_TRUE(r.triggers.empty());
}

TEST(RealRecordings, AtisDatFirstRecordsDecodeAsTheirBytesSay) {
    auto reader = open_reader(real_data("atis_ncars_tonic.dat"));
    const Recording r = read_all(*reader);
    EXPECT_EQ(r.info.format, EventFormat::Dat);
    // 93 header bytes (text, type, size), then 8-byte records to the end of the file.
    EXPECT_EQ(r.info.data_offset, 93u);
    EXPECT_EQ(r.cd.size(), (r.info.size_bytes - 93) / 8);
    // Bytes 93-108: 00000000 19000200 | 23000000 43c00800, read by hand from the file.
    EXPECT_EQ(r.cd[0], (EventCD{0x19, 0x00020019 >> 14, 0, 0}));
    EXPECT_EQ(r.cd[1], (EventCD{0x43, (0x0008c043 >> 14) & 0x3FFF, 0, 0x23}));
    EXPECT_TRUE(std::is_sorted(r.cd.begin(), r.cd.end(), [](auto& a, auto& b) { return a.t < b.t; }));
}

// Streaming: any batch size gives the same events, and memory bytes give what the file gives.
class EveryRecording : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryRecording, BatchSizeDoesNotChangeTheEvents) {
    const Recording whole = read_all(real_data(GetParam()));
    for (const std::size_t batch_size : {std::size_t{1}, std::size_t{7}, std::size_t{4096}, SIZE_MAX}) {
        auto reader = open_reader(real_data(GetParam()));
        std::vector<EventCD> cd;
        std::vector<EventExtTrigger> triggers;
        EventBatch batch;
        while (reader->read(batch, batch_size)) {
            // At most the size asked, except that a batch always has room for one EVT word's events.
            ASSERT_LE(batch.cd.size(), std::max<std::size_t>(batch_size, 12));
            ASSERT_LE(batch.triggers.size(), std::max<std::size_t>(batch_size, 12));
            cd.insert(cd.end(), batch.cd.begin(), batch.cd.end());
            triggers.insert(triggers.end(), batch.triggers.begin(), batch.triggers.end());
        }
        EXPECT_EQ(cd, whole.cd) << "batch size " << batch_size;
        EXPECT_EQ(triggers, whole.triggers) << "batch size " << batch_size;
    }
}

TEST_P(EveryRecording, AMemoryReaderGivesWhatTheFileGives) {
    const Recording from_file = read_all(real_data(GetParam()));
    const std::vector<std::uint8_t> bytes = test::read_bytes(real_data(GetParam()));
    auto reader = open_memory_reader(bytes, "memory");
    const Recording from_memory = read_all(*reader);
    EXPECT_EQ(from_memory.cd, from_file.cd);
    EXPECT_EQ(from_memory.triggers, from_file.triggers);
}

INSTANTIATE_TEST_SUITE_P(Real, EveryRecording,
                         ::testing::Values("gen3_evt2_faery.raw", "gen3_evt2_expelliarmus.raw",
                                           "gen41_evt3_expelliarmus.raw", "imx636_evt3_trigger.raw",
                                           "atis_ncars_tonic.dat", "dvxplorer_tonic.aedat4"));

}  // namespace
}  // namespace ergbd
