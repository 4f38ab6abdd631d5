// Any writer followed by any reader gives back the same events, exactly: on generated streams (fixed seeds) that
// exercise time-counter wraps and vectorised EVT3 runs, and on the real recordings.

#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "ergbd/io/random_events.hpp"
#include "ergbd/io/raw/evt2.hpp"
#include "ergbd/io/raw/evt3.hpp"
#include "ergbd/io/reader.hpp"
#include "ergbd/io/writer.hpp"
#include "test_support.hpp"

namespace ergbd {
namespace {

struct Target {
    EventFormat format;
    const char* file;
};
const Target kTargets[] = {{EventFormat::Evt2, "out.raw"},
                           {EventFormat::Evt3, "out.raw"},
                           {EventFormat::Dat, "out_cd.dat"},
                           {EventFormat::Csv, "out.csv"}};

class RoundTrip : public test::ScratchDir {
protected:
    // Writes `batches` batches of generated events to `target`, reads them back, and compares.
    void check(const Target& target, const RandomEventsOptions& options, std::size_t batches, std::size_t per_batch) {
        RandomEvents generator(options);
        Recording expected;
        const auto path = this->path(target.file);
        {
            auto writer = open_writer(path, target.format, {.geometry = options.geometry});
            EventBatch batch;
            for (std::size_t i = 0; i < batches; ++i) {
                generator.next(batch, per_batch);
                writer->write(batch);
                expected.cd.insert(expected.cd.end(), batch.cd.begin(), batch.cd.end());
                expected.triggers.insert(expected.triggers.end(), batch.triggers.begin(), batch.triggers.end());
            }
            writer->close();
        }
        const Recording back = read_all(path);
        EXPECT_EQ(back.info.format, target.format);
        EXPECT_EQ(back.info.geometry, options.geometry);
        ASSERT_EQ(back.cd.size(), expected.cd.size()) << format_name(target.format);
        EXPECT_EQ(back.cd, expected.cd) << format_name(target.format);
        EXPECT_EQ(back.triggers, expected.triggers) << format_name(target.format);
    }
};

TEST_F(RoundTrip, GeneratedEventsWithTriggersThroughEveryFormat) {
    RandomEventsOptions o;
    o.seed = 7;
    o.start_t = 123'456;
    o.trigger_period_us = 1000;
    o.trigger_width_us = 270;
    for (const Target& t : kTargets) check(t, o, 5, 20'000);
}

TEST_F(RoundTrip, AWriterNotClosedLeavesNoFileThatLooksDone) {
    // A run that fails before close(): neither the file nor its partial name is left, in any format.
    RandomEvents generator({.geometry = {640, 480}, .trigger_period_us = 500});
    EventBatch batch;
    generator.next(batch, 10'000);
    for (const Target& target : kTargets) {
        {
            auto writer = open_writer(path(target.file), target.format, {.geometry = {640, 480}});
            writer->write(batch);
        }
        std::vector<std::string> left;
        for (const auto& entry : std::filesystem::directory_iterator(dir_)) left.push_back(entry.path().string());
        EXPECT_TRUE(left.empty()) << format_name(target.format) << ": " << fmt::format("{}", fmt::join(left, ", "));
    }
}

TEST_F(RoundTrip, TriggerFilesOnlyWhenThereAreTriggersAndNeverBesideADevice) {
    RandomEvents generator({.geometry = {640, 480}});  // no triggers
    EventBatch batch;
    generator.next(batch, 1000);
    ASSERT_TRUE(batch.triggers.empty());
    for (const auto& [format, file] : {std::pair{EventFormat::Csv, "a.csv"}, std::pair{EventFormat::Dat, "a.dat"}}) {
        auto writer = open_writer(path(file), format, {.geometry = {640, 480}});
        writer->write(batch);
        writer->close();
        EXPECT_EQ(writer->paths().size(), 1u);
        EXPECT_FALSE(std::filesystem::exists(trigger_sibling_path(path(file)))) << file;
    }
    // Into /dev/null: the edges are counted, no /dev/null_trigger.csv is made.
    batch.triggers.push_back({1, batch.cd.back().t, 0});
    auto writer = open_writer("/dev/null", EventFormat::Csv, {.geometry = {640, 480}});
    writer->write(batch);
    writer->close();
    EXPECT_EQ(writer->triggers_not_written(), 1u);
    EXPECT_FALSE(std::filesystem::exists("/dev/null_trigger.csv"));
}

TEST_F(RoundTrip, LargeSensorThroughEveryFormat) {
    RandomEventsOptions o;
    o.seed = 8;
    o.geometry = {1280, 720};
    o.run_fraction = 0.8;
    for (const Target& t : kTargets) check(t, o, 3, 30'000);
}

TEST_F(RoundTrip, Evt3AcrossSeveralTimeCounterWraps) {
    RandomEventsOptions o;
    o.seed = 9;
    o.start_t = 3 * raw::evt3::kTimeLoop - 20'000;  // starts in the fourth counter period
    o.mean_gap_us = 2'000'000;                      // sparse: crosses a wrap every few events
    o.trigger_period_us = 5'000'000;
    check({EventFormat::Evt3, "wraps.raw"}, o, 4, 200);
}

TEST_F(RoundTrip, Evt2AcrossATimeCounterWrap) {
    RandomEventsOptions o;
    o.seed = 10;
    o.start_t = raw::evt2::kTimeLoop - 50'000;  // 4.77 hours in: the 2^34 us counter wraps during the stream
    o.mean_gap_us = 20;
    o.trigger_period_us = 4000;
    check({EventFormat::Evt2, "wraps.raw"}, o, 4, 5'000);
}

TEST_F(RoundTrip, DatAcrossIts32BitTimestampWrap) {
    RandomEventsOptions o;
    o.seed = 11;
    o.start_t = (std::int64_t{1} << 32) - 30'000;
    o.mean_gap_us = 10;
    o.trigger_period_us = 2000;
    check({EventFormat::Dat, "wraps_cd.dat"}, o, 4, 5'000);
}

TEST_F(RoundTrip, DatStepBackAcrossItsTimestampWrap) {
    // Real data steps back a few microseconds; across the 32-bit wrap that must not cost (or gain) a wrap.
    const std::int64_t wrap = std::int64_t{1} << 32;
    std::vector<EventCD> cd;
    const std::int64_t quarter = wrap / 4;
    for (const std::int64_t t : {wrap - 10, wrap + 5, wrap - 3, wrap + 10, wrap + quarter, wrap + 2 * quarter,
                                 wrap + 3 * quarter, 2 * wrap - 5, 2 * wrap + 2, 2 * wrap - 2}) {
        cd.push_back({1, 2, 1, t});
    }
    const std::vector<EventExtTrigger> triggers{{1, wrap - 4, 0}, {0, wrap + 1, 0}, {1, wrap - 1, 0}};
    {
        auto writer = open_writer(path("back_cd.dat"), EventFormat::Dat, {});
        writer->write(cd, triggers);
        writer->close();
    }
    const Recording back = read_all(path("back_cd.dat"));
    EXPECT_EQ(back.cd, cd);
    EXPECT_EQ(back.triggers, triggers);
}

TEST_F(RoundTrip, WritersRefuseEventsOutsideTheirGeometry) {
    const EventCD outside{700, 10, 1, 5};
    for (const Target& t : kTargets) {
        auto writer = open_writer(path(t.file), t.format, {.geometry = {640, 480}});
        EXPECT_THROW(writer->write(std::span(&outside, 1), {}), std::invalid_argument) << format_name(t.format);
    }
    auto csv = open_writer(path("bad.csv"), EventFormat::Csv, {});
    const EventCD polarity2{1, 1, 2, 5};
    EXPECT_THROW(csv->write(std::span(&polarity2, 1), {}), std::invalid_argument);
    const EventExtTrigger negative_id{1, 5, -1};
    EXPECT_THROW(csv->write({}, std::span(&negative_id, 1)), std::invalid_argument);
}

TEST_F(RoundTrip, CsvNamedLikeATriggerFileStillHoldsCdEvents) {
    // The kind of a CSV file is told by its lines (four fields, or three), not by a "_trigger" in its name.
    RandomEventsOptions o;
    o.seed = 14;
    o.trigger_period_us = 300;
    check({EventFormat::Csv, "scene_trigger.csv"}, o, 1, 3000);
    const Recording triggers_alone = read_all(path("scene_trigger_trigger.csv"));
    EXPECT_TRUE(triggers_alone.cd.empty());
    EXPECT_FALSE(triggers_alone.triggers.empty());
}

TEST_F(RoundTrip, TriggerFileReadOnItsOwn) {
    RandomEventsOptions o;
    o.seed = 15;
    o.trigger_period_us = 500;
    check({EventFormat::Dat, "alone_cd.dat"}, o, 1, 5000);
    const Recording both = read_all(path("alone_cd.dat"));
    const Recording alone = read_all(path("alone_trigger.dat"));
    EXPECT_TRUE(alone.cd.empty());
    EXPECT_EQ(alone.triggers, both.triggers);
}

TEST_F(RoundTrip, Evt3UsesVectorsWhereTheyAreShorter) {
    RandomEventsOptions runs;
    runs.seed = 12;
    runs.run_fraction = 1.0;
    runs.mean_gap_us = 5;
    check({EventFormat::Evt3, "runs.raw"}, runs, 1, 100'000);
    auto reader = open_reader(path("runs.raw"));
    const Recording r = read_all(*reader);
    std::uint64_t words = 0;
    std::uint64_t vector_words = 0;
    for (const auto& [name, n] : reader->stats().words_by_type) {
        words += n;
        if (name == "VECT_12" || name == "VECT_8") vector_words += n;
    }
    EXPECT_GT(vector_words, 0u);
    // With runs along rows, fewer words than events: one EVT_ADDR_X per event would need at least as many.
    EXPECT_LT(words, r.cd.size());

    RandomEventsOptions singles;
    singles.seed = 13;
    singles.run_fraction = 0.0;
    check({EventFormat::Evt3, "singles.raw"}, singles, 1, 20'000);
    auto single_reader = open_reader(path("singles.raw"));
    read_all(*single_reader);
    for (const auto& [name, n] : single_reader->stats().words_by_type) {
        EXPECT_TRUE(name != "VECT_12" && name != "VECT_8" && name != "VECT_BASE_X") << name;  // no gain for singles
    }
}

TEST_F(RoundTrip, EncoderRefusesWhatTheFormatCannotCarry) {
    auto evt3 = open_writer(path("bad.raw"), EventFormat::Evt3, {.geometry = {640, 480}});
    const EventCD wide{2048, 0, 1, 0};
    EXPECT_THROW(evt3->write(std::span(&wide, 1), {}), std::invalid_argument);
    const EventCD negative{1, 1, 1, -5};
    EXPECT_THROW(evt3->write(std::span(&negative, 1), {}), std::invalid_argument);
    const EventExtTrigger channel16{1, 10, 16};
    EXPECT_THROW(evt3->write({}, std::span(&channel16, 1)), std::invalid_argument);
    auto dat = open_writer(path("bad.dat"), EventFormat::Dat, {});
    const EventCD late{1, 1, 1, std::int64_t{1} << 33};
    EXPECT_THROW(dat->write(std::span(&late, 1), {}), std::invalid_argument);
    EXPECT_THROW(open_writer(path("x.raw"), EventFormat::Evt21, {}), std::invalid_argument);
}

TEST_F(RoundTrip, TriggerHeavyCsvKeepsBatchesBounded) {
    // One CD event and many trigger edges: no batch may hold more triggers than asked.
    std::string cd = "%geometry:640,480\n5,5,1,10\n";
    std::string trig;
    for (int i = 0; i < 20000; ++i) trig += fmt::format("{},3,{}\n", i % 2, i);
    test::write_bytes(path("few.csv"), test::bytes_of(cd));
    test::write_bytes(path("few_trigger.csv"), test::bytes_of(trig));
    auto reader = open_reader(path("few.csv"));
    EventBatch batch;
    std::vector<EventExtTrigger> all;
    while (reader->read(batch, 10)) {
        ASSERT_LE(batch.triggers.size(), 10u);
        all.insert(all.end(), batch.triggers.begin(), batch.triggers.end());
    }
    ASSERT_EQ(all.size(), 20000u);
    for (std::size_t i = 0; i < all.size(); ++i) ASSERT_EQ(all[i].t, static_cast<timestamp_us>(i));
}

class RealRoundTrip : public test::ScratchDir, public ::testing::WithParamInterface<const char*> {};

TEST_P(RealRoundTrip, RealRecordingThroughEveryWriter) {
    const Recording original = read_all(test::real_data(GetParam()));
    for (const Target& t : kTargets) {
        const auto out = path(t.file);
        {
            auto writer = open_writer(out, t.format, {.geometry = original.info.geometry});
            writer->write(original.cd, original.triggers);
            writer->close();
        }
        const Recording back = read_all(out);
        EXPECT_EQ(back.cd, original.cd) << GetParam() << " via " << format_name(t.format);
        EXPECT_EQ(back.triggers, original.triggers) << GetParam() << " via " << format_name(t.format);
    }
}

INSTANTIATE_TEST_SUITE_P(Real, RealRoundTrip,
                         ::testing::Values("gen3_evt2_faery.raw", "gen41_evt3_expelliarmus.raw",
                                           "imx636_evt3_trigger.raw", "atis_ncars_tonic.dat"));

}  // namespace
}  // namespace ergbd
