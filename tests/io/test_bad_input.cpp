// Bad input: a clear InputError naming the file, the byte offset and what was expected; never a crash or a hang;
// and the events decoded before the problem are not lost.

#include <random>

#include <gtest/gtest.h>

#include "ergbd/io/errors.hpp"
#include "ergbd/io/reader.hpp"
#include "raw_builder.hpp"
#include "test_support.hpp"

namespace ergbd {
namespace {

using test::RawBuilder;

class BadInput : public test::ScratchDir {
protected:
    // Reads everything it can; returns the events before the problem and the problem.
    struct Outcome {
        std::vector<EventCD> cd;
        std::optional<InputError> error;
    };
    static Outcome read_until_error(const std::filesystem::path& p, const ReaderOptions& options = {}) {
        Outcome o;
        try {
            auto reader = open_reader(p, options);
            EventBatch batch;
            while (reader->read(batch)) o.cd.insert(o.cd.end(), batch.cd.begin(), batch.cd.end());
        } catch (const InputError& e) {
            o.error = e;
        }
        return o;
    }
    static std::string message(const Outcome& o) { return o.error ? o.error->what() : "(no error)"; }
};

TEST_F(BadInput, EmptyFile) {
    for (const char* name : {"empty.raw", "empty.dat", "empty.csv", "empty.bin"}) {
        test::write_bytes(path(name), {});
        const Outcome o = read_until_error(path(name));
        ASSERT_TRUE(o.error) << name;
        EXPECT_EQ(o.error->byte_offset(), 0u);
        EXPECT_NE(message(o).find("empty"), std::string::npos) << message(o);
        EXPECT_NE(message(o).find(name), std::string::npos) << message(o);
    }
}

TEST_F(BadInput, TruncatedRawKeepsTheEventsBeforeTheCut) {
    const auto original = test::read_bytes(test::real_data("gen3_evt2_faery.raw"));
    const Recording whole = read_all(test::real_data("gen3_evt2_faery.raw"));
    // Cut in the middle of word 1001.
    const std::size_t header = whole.info.data_offset;
    const std::size_t cut = header + 4 * 1001 + 2;
    std::size_t cd_words = 0;  // CD_OFF and CD_ON words among the first 1001, counted from the bytes
    for (std::size_t i = 0; i < 1001; ++i) cd_words += (original[header + 4 * i + 3] >> 4) <= 1 ? 1 : 0;
    test::write_bytes(path("cut.raw"), {original.begin(), original.begin() + static_cast<std::ptrdiff_t>(cut)});
    const Outcome o = read_until_error(path("cut.raw"));
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.error->byte_offset(), cut - 2);
    EXPECT_NE(message(o).find("truncated"), std::string::npos) << message(o);
    ASSERT_EQ(o.cd.size(), cd_words);
    EXPECT_TRUE(std::equal(o.cd.begin(), o.cd.end(), whole.cd.begin()));
}

TEST_F(BadInput, TruncatedDatRecord) {
    const auto original = test::read_bytes(test::real_data("atis_ncars_tonic.dat"));
    test::write_bytes(path("cut.dat"), {original.begin(), original.begin() + 93 + 8 * 10 + 5});
    const Outcome o = read_until_error(path("cut.dat"));
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.cd.size(), 10u);
    EXPECT_EQ(o.error->byte_offset(), 93u + 80u);
}

TEST_F(BadInput, HeaderThatLiesAboutTheFormat) {
    // EVT 2.0 data under an EVT 3.0 header: the first words already address pixels beyond the stated sensor.
    const Recording evt2 = read_all(test::real_data("gen3_evt2_faery.raw"));
    auto data = test::read_bytes(test::real_data("gen3_evt2_faery.raw"));
    std::vector<std::uint8_t> lying = test::bytes_of("% evt 3.0\n% geometry 640x480\n% end\n");
    lying.insert(lying.end(), data.begin() + static_cast<std::ptrdiff_t>(evt2.info.data_offset), data.end());
    test::write_bytes(path("lying3.raw"), lying);
    const Outcome o3 = read_until_error(path("lying3.raw"));
    ASSERT_TRUE(o3.error);
    EXPECT_NE(message(o3).find("outside the 640x480 sensor"), std::string::npos) << message(o3);

    // And EVT 3.0 data under an EVT 2.0 header.
    const Recording evt3 = read_all(test::real_data("gen41_evt3_expelliarmus.raw"));
    data = test::read_bytes(test::real_data("gen41_evt3_expelliarmus.raw"));
    lying = test::bytes_of("% evt 2.0\n% geometry 1280x720\n% end\n");
    lying.insert(lying.end(), data.begin() + static_cast<std::ptrdiff_t>(evt3.info.data_offset), data.end());
    test::write_bytes(path("lying2.raw"), lying);
    const Outcome o2 = read_until_error(path("lying2.raw"));
    ASSERT_TRUE(o2.error);
    EXPECT_TRUE(o2.error->byte_offset().has_value());
    EXPECT_NE(message(o2).find("outside the 1280x720 sensor"), std::string::npos) << message(o2);
}

TEST_F(BadInput, HeaderThatContradictsItself) {
    test::write_bytes(path("contradiction.raw"), test::bytes_of("% evt 3.0\n% format EVT2;width=640;height=480\n"));
    const Outcome o = read_until_error(path("contradiction.raw"));
    ASSERT_TRUE(o.error);
    EXPECT_NE(message(o).find("contradicts"), std::string::npos) << message(o);

    test::write_bytes(path("sizes.raw"), test::bytes_of("% format EVT3;width=640;height=480\n% geometry 320x240\n"));
    const Outcome sizes = read_until_error(path("sizes.raw"));
    ASSERT_TRUE(sizes.error);
    EXPECT_NE(message(sizes).find("'% geometry 320x240'"), std::string::npos) << message(sizes);
    EXPECT_NE(message(sizes).find("640x480"), std::string::npos) << message(sizes);
}

TEST_F(BadInput, RawHeaderWithoutAFormat) {
    test::write_bytes(path("noformat.raw"), test::bytes_of("% Date 2020-01-01 00:00:00\n% serial_number 1\n"));
    // Looks like neither RAW nor DAT by its keys: the .raw extension decides, and the header cannot name a format.
    const Outcome o = read_until_error(path("noformat.raw"));
    ASSERT_TRUE(o.error);
    EXPECT_NE(message(o).find("--input-format"), std::string::npos) << message(o);
}

TEST_F(BadInput, RandomBytesNeverCrashOrHang) {
    std::mt19937_64 rng(2024);
    for (int round = 0; round < 40; ++round) {
        std::vector<std::uint8_t> noise(1 + rng() % 20000);
        for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
        const std::vector<std::pair<std::string, std::string>> variants{
            {"noise.raw", ""},
            {"noise3.raw", "% evt 3.0\n% geometry 640x480\n% end\n"},
            {"noise2.raw", "% evt 2.0\n% geometry 640x480\n% end\n"},
            {"noise21.raw", "% evt 2.1\n% geometry 640x480\n% end\n"},
            {"noise.dat", "% Version 2\n% Width 640\n% Height 480\n"},
            {"noise.csv", ""},
        };
        for (const auto& [name, header] : variants) {
            std::vector<std::uint8_t> bytes = test::bytes_of(header);
            if (name == "noise.dat") bytes.insert(bytes.end(), {12, 8});
            bytes.insert(bytes.end(), noise.begin(), noise.end());
            test::write_bytes(path(name), bytes);
            const Outcome o = read_until_error(path(name));
            for (const EventCD& e : o.cd) ASSERT_TRUE((Geometry{640, 480}).contains(e.x, e.y)) << name;
            if (header.empty()) {
                EXPECT_TRUE(o.error) << name << " round " << round;  // no header: not a recording
            }
        }
    }
}

TEST_F(BadInput, NotAnEventRecording) {
    test::write_bytes(path("picture.png"), {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n', 0, 0, 0, 13});
    const Outcome png = read_until_error(path("picture.png"));
    ASSERT_TRUE(png.error);
    EXPECT_NE(message(png).find("not an event recording"), std::string::npos) << message(png);

    test::write_bytes(path("notes.raw"), test::bytes_of("hello, this is text\n"));
    EXPECT_TRUE(read_until_error(path("notes.raw")).error);
}

TEST_F(BadInput, HeaderlessEvtDataReadsWhenTheUserNamesTheFormat) {
    RawBuilder b("");
    b.w16(0x8, 1).w16(0x0, 3).w16(0x2, 4);
    test::write_bytes(path("headerless.bin"), b.bytes);
    EXPECT_TRUE(read_until_error(path("headerless.bin")).error);
    const Outcome o =
        read_until_error(path("headerless.bin"), {.format = EventFormat::Evt3, .geometry = Geometry{8, 8}, .on_bad_word = {}});
    ASSERT_FALSE(o.error) << message(o);
    ASSERT_EQ(o.cd.size(), 1u);
    EXPECT_EQ(o.cd[0], (EventCD{4, 3, 0, 4096}));
}

TEST_F(BadInput, DatWithABadTypeByte) {
    std::vector<std::uint8_t> bytes = test::bytes_of("% Version 2\n% Width 640\n% Height 480\n");
    const std::size_t at = bytes.size();
    bytes.insert(bytes.end(), {7, 8, 0, 0, 0, 0, 0, 0, 0, 0});
    test::write_bytes(path("type.dat"), bytes);
    const Outcome o = read_until_error(path("type.dat"));
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.error->byte_offset(), at);
    EXPECT_NE(message(o).find("expected 0 (Event2D), 12 (EventCD) or 14"), std::string::npos) << message(o);
}

TEST_F(BadInput, DatEventOutsideTheStatedGeometry) {
    std::vector<std::uint8_t> bytes = test::bytes_of("% Version 2\n% Width 64\n% Height 48\n");
    bytes.insert(bytes.end(), {12, 8});
    test::append(bytes, std::uint32_t{5});
    test::append(bytes, std::uint32_t{10 | (20u << 14)});
    test::append(bytes, std::uint32_t{6});
    test::append(bytes, std::uint32_t{64 | (20u << 14)});
    test::write_bytes(path("outside.dat"), bytes);
    const Outcome o = read_until_error(path("outside.dat"));
    ASSERT_TRUE(o.error);
    ASSERT_EQ(o.cd.size(), 1u);
    EXPECT_NE(message(o).find("x=64"), std::string::npos) << message(o);
}

TEST_F(BadInput, CsvMalformedLineNamesTheLineAndOffset) {
    test::write_bytes(path("bad.csv"), test::bytes_of("%geometry:640,480\n1,2,1,100\n3,4,0,101\n5,six,1,102\n"));
    const Outcome o = read_until_error(path("bad.csv"));
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.cd.size(), 2u);
    EXPECT_EQ(o.error->byte_offset(), 18u + 10u + 10u);
    EXPECT_NE(message(o).find("line 4"), std::string::npos) << message(o);

    test::write_bytes(path("outside.csv"), test::bytes_of("%geometry:640,480\n640,2,1,100\n"));
    EXPECT_NE(message(read_until_error(path("outside.csv"))).find("outside the 640x480"), std::string::npos);
}

TEST_F(BadInput, CsvOffsetsStayExactPastTheFirstMegabyte) {
    // Lines that straddle the reader's 1 MiB chunks must not shift the reported offsets.
    std::string text = "%geometry:640,480\n";
    while (text.size() < 3 * (std::size_t{1} << 20)) text += "123,456,1,1234567890\n";
    const std::size_t bad_at = text.size();
    text += "1,2,3,4,5\n";
    test::write_bytes(path("big.csv"), test::bytes_of(text));
    const Outcome o = read_until_error(path("big.csv"));
    ASSERT_TRUE(o.error);
    EXPECT_EQ(o.error->byte_offset(), bad_at);
    EXPECT_EQ(o.cd.size(), (bad_at - 18) / 21);
}

TEST_F(BadInput, CsvTimesTooLargeToSubtractAreRefused) {
    test::write_bytes(path("huge.csv"), test::bytes_of("1,1,1,9223372036854775807\n1,1,1,-9223372036854775807\n"));
    const Outcome o = read_until_error(path("huge.csv"));
    ASSERT_TRUE(o.error);
    EXPECT_NE(message(o).find("2^62"), std::string::npos) << message(o);
}

TEST_F(BadInput, MissingFileIsAFileError) {
    EXPECT_THROW(open_reader(path("does_not_exist.raw")), FileError);
    EXPECT_THROW(open_reader(dir_), FileError);
}

}  // namespace
}  // namespace ergbd
