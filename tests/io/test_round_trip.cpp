// Any writer followed by any reader gives back the same events, exactly: on generated streams (fixed seeds) that
// exercise time-counter wraps and vectorised EVT3 runs, and on the real recordings.

#include <gtest/gtest.h>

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
        EventBatch expected;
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
        EXPECT_NE(name, "VECT_12");  // isolated events gain nothing from vectors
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
