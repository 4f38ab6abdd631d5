// Decoding ahead on a thread of its own: the same batches, in the same order, with the same error after them.

#include <gtest/gtest.h>

#include "ergbd/io/read_ahead.hpp"
#include "test_support.hpp"

namespace ergbd {
namespace {

class ReadAhead : public test::ScratchDir {};

TEST_F(ReadAhead, GivesTheReadersEventsAndTriggersInOrder) {
    // The imx636 recording: CD events and trigger edges; small batches and a short queue, so that the decoder
    // waits for the reader again and again.
    const auto file = test::real_data("imx636_evt3_trigger.raw");
    const Recording whole = read_all(file);
    ASSERT_GT(whole.triggers.size(), 0u);
    auto reader = read_ahead(open_reader(file), 2, 1000);
    EXPECT_EQ(reader->info().geometry.width, whole.info.geometry.width);
    std::vector<EventCD> cd;
    std::vector<EventExtTrigger> triggers;
    EventBatch batch;
    std::size_t batches = 0;
    while (reader->read(batch)) {
        EXPECT_LE(batch.cd.size(), 1000u + 12u);  // the asked size, and room for one word's events
        cd.insert(cd.end(), batch.cd.begin(), batch.cd.end());
        triggers.insert(triggers.end(), batch.triggers.begin(), batch.triggers.end());
        ++batches;
    }
    EXPECT_GT(batches, whole.cd.size() / 1013);
    EXPECT_FALSE(reader->read(batch));  // and stays at the end
    ASSERT_EQ(cd.size(), whole.cd.size());
    EXPECT_TRUE(std::equal(cd.begin(), cd.end(), whole.cd.begin()));
    ASSERT_EQ(triggers.size(), whole.triggers.size());
    EXPECT_TRUE(std::equal(triggers.begin(), triggers.end(), whole.triggers.begin()));
    EXPECT_EQ(reader->bytes_consumed(), whole.info.size_bytes);
}

TEST_F(ReadAhead, ThrowsTheReadersErrorAfterEveryEventBeforeIt) {
    const auto original = test::read_bytes(test::real_data("gen3_evt2_faery.raw"));
    const std::size_t data_offset = read_all(test::real_data("gen3_evt2_faery.raw")).info.data_offset;
    const std::size_t cut = data_offset + 4 * 50'001 + 2;  // in the middle of a word
    test::write_bytes(path("cut.raw"), {original.begin(), original.begin() + static_cast<std::ptrdiff_t>(cut)});
    const auto read = [&](std::unique_ptr<EventReader> reader, std::string& error) {
        std::size_t events = 0;
        EventBatch batch;
        try {
            while (reader->read(batch)) events += batch.cd.size();
        } catch (const InputError& e) {
            error = e.what();
        }
        return events;
    };
    std::string direct, ahead;
    const std::size_t expected = read(open_reader(path("cut.raw")), direct);
    ASSERT_NE(direct.find("truncated"), std::string::npos) << direct;
    EXPECT_EQ(read(read_ahead(open_reader(path("cut.raw")), 1, 4096), ahead), expected);
    EXPECT_EQ(ahead, direct);
}

TEST_F(ReadAhead, StopsDecodingWhenDroppedHalfWay) {
    // The decoder waits for room in a full queue; dropping the reader must stop and join it (a hang here is the
    // test's timeout).
    auto reader = read_ahead(open_reader(test::real_data("gen3_evt2_expelliarmus.raw")), 1, 1000);
    EventBatch batch;
    ASSERT_TRUE(reader->read(batch));
    EXPECT_GT(batch.cd.size(), 0u);
    reader.reset();
    EXPECT_EQ(reader, nullptr);
}

}  // namespace
}  // namespace ergbd
