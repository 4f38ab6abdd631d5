// The LightCrafter 4500 export: bit-plane packing, LUT words and the USB HID bytes, against TI's documented layouts
// and byte sequences worked out by hand from them.

#include <random>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "ergbd/pattern/lightcrafter.hpp"
#include "test_support.hpp"

namespace ergbd::pattern::lcr4500 {
namespace {

std::vector<std::uint8_t> bytes(std::initializer_list<int> v) {
    return {v.begin(), v.end()};
}
std::vector<std::uint8_t> head(const std::array<std::uint8_t, kReportBytes>& r, std::size_t n) {
    return {r.begin(), r.begin() + static_cast<std::ptrdiff_t>(n)};
}

TEST(BitPlanes, PatternNumbersGoToGreenThenRedThenBlue) {
    std::vector<cv::Mat1b> planes(24, cv::Mat1b(Dmd::kRows, Dmd::kColumns, static_cast<unsigned char>(0)));
    for (auto& p : planes) p = p.clone();
    planes[0](5, 7) = 255;   // G0
    planes[9](5, 7) = 255;   // R1
    planes[23](5, 7) = 255;  // B7
    const auto images = pack_bit_planes(planes);
    ASSERT_EQ(images.size(), 1u);
    const cv::Vec3b px = images[0](5, 7);  // B, G, R bytes as in the BMP
    EXPECT_EQ(px[1], 0x01);
    EXPECT_EQ(px[2], 0x02);
    EXPECT_EQ(px[0], 0x80);
    EXPECT_EQ(images[0](5, 8), cv::Vec3b(0, 0, 0));
}

class BitPlaneFiles : public test::ScratchDir {};

TEST_F(BitPlaneFiles, PackedPlanesSurviveABmpRoundTrip) {
    std::mt19937 rng(3);
    std::vector<cv::Mat1b> planes;
    for (int k = 0; k < 30; ++k) {
        cv::Mat1b p(Dmd::kRows, Dmd::kColumns);
        for (auto it = p.begin(); it != p.end(); ++it) *it = (rng() & 1) ? 255 : 0;
        planes.push_back(p);
    }
    const auto images = pack_bit_planes(planes);
    ASSERT_EQ(images.size(), 2u);
    for (std::size_t i = 0; i < images.size(); ++i) {
        const auto file = path(fmt::format("image_{}.bmp", i));
        ASSERT_TRUE(cv::imwrite(file.string(), images[i]));
        const cv::Mat back = cv::imread(file.string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(back.type(), CV_8UC3);  // 24-bit, as the DLPC350 firmware builder takes
        for (int n = 0; n < 24 && i * 24 + static_cast<std::size_t>(n) < planes.size(); ++n) {
            EXPECT_EQ(cv::countNonZero(unpack_bit_plane(back, n) != planes[i * 24 + static_cast<std::size_t>(n)]), 0);
        }
    }
}

TEST(LutEntry, WordsMatchTheFirmwareDefaults) {
    // TI's default sequence in the DLPC350 firmware: 8-bit patterns 0, 1, 2 in red, green, blue, insert black.
    EXPECT_EQ((LutEntry{0, 0, 8, Led::Red, false, true, true}).word(), 0x061800u);
    EXPECT_EQ((LutEntry{0, 1, 8, Led::Green, false, true, false}).word(), 0x022804u);
    EXPECT_EQ((LutEntry{0, 2, 8, Led::Blue, false, true, false}).word(), 0x024808u);
    EXPECT_EQ((LutEntry{3, 23, 1, Led::White, true, false, false, true}).word(), 0x09715Fu);
}

TEST(HidMessages, HeaderLengthAndCommandBytes) {
    const HidMessage mode = make_message("", 0x1A1B, {1}, false, 0);
    ASSERT_EQ(mode.reports.size(), 1u);
    EXPECT_EQ(head(mode.reports[0], 8), bytes({0x40, 0x00, 0x03, 0x00, 0x1B, 0x1A, 0x01, 0x00}));
    const HidMessage timing = make_message("", 0x1A29, {0x10, 0x27, 0, 0, 0x10, 0x27, 0, 0}, false, 5);
    EXPECT_EQ(head(timing.reports[0], 14),
              bytes({0x40, 0x05, 0x0A, 0x00, 0x29, 0x1A, 0x10, 0x27, 0x00, 0x00, 0x10, 0x27, 0x00, 0x00}));
    const HidMessage read = make_message("", 0x1A1A, {}, true, 9);
    EXPECT_EQ(head(read.reports[0], 6), bytes({0xC0, 0x00, 0x02, 0x00, 0x1A, 0x1A}));
}

TEST(HidMessages, LongMessagesContinueWithRawBytes) {
    std::vector<std::uint8_t> data(72);
    for (std::size_t i = 0; i < data.size(); ++i) data[i] = static_cast<std::uint8_t>(i + 1);
    const HidMessage lut = make_message("", 0x1A34, data, false, 0);
    ASSERT_EQ(lut.reports.size(), 2u);
    EXPECT_EQ(head(lut.reports[0], 6), bytes({0x40, 0x00, 0x4A, 0x00, 0x34, 0x1A}));
    EXPECT_EQ(lut.reports[0][6], 1);    // data[0]
    EXPECT_EQ(lut.reports[0][63], 58);  // data[57]: 58 data bytes in the first report
    EXPECT_EQ(lut.reports[1][0], 59);   // data[58] starts the second, with no header
    EXPECT_EQ(lut.reports[1][13], 72);
    for (int i = 14; i < kReportBytes; ++i) EXPECT_EQ(lut.reports[1][i], 0) << i;
}

std::vector<std::uint16_t> commands(const std::vector<HidMessage>& stream) {
    std::vector<std::uint16_t> c;
    for (const auto& m : stream) c.push_back(m.command);
    return c;
}

// The data of the nth message (from 0) with this command.
std::vector<std::uint8_t> data_of(const std::vector<HidMessage>& stream, std::uint16_t command, int nth = 0) {
    for (const auto& m : stream) {
        if (m.command == command && !m.read && nth-- == 0) return m.data;
    }
    return {};
}

TEST(CommandStream, VariableExposureForASequenceWithAnId) {
    // Mode 2 with one line: ID 260 us, then D1 235 us; both planes fit one image.
    const Program program = make_program(make_sequence(parse_sequence_name("M2L1")));
    ASSERT_TRUE(program.variable_exposure);
    ASSERT_EQ(program.lut.size(), 2u);
    EXPECT_EQ(program.image_lut, std::vector<int>{0});
    const auto stream = command_stream(program);
    EXPECT_EQ(commands(stream), (std::vector<std::uint16_t>{0x1A24, 0x1A1B, 0x1A22, 0x1A1D, 0x1A07, 0x1A40, 0x1A23,
                                                            0x1A33, 0x1A3F, 0x1A3E, 0x1A3F, 0x1A3E, 0x1A33, 0x1A33,
                                                            0x1A3F, 0x1A34, 0x1A33, 0x1A1A, 0x1A1A, 0x1A24}));
    EXPECT_EQ(data_of(stream, 0x1A24, 0), bytes({0x00}));           // stop first
    EXPECT_EQ(data_of(stream, 0x1A1D), bytes({0x00, 0xBB, 0xBB}));  // TRIG_OUT_1 not inverted, no delays
    EXPECT_EQ(data_of(stream, 0x1A07), bytes({0x08}));              // LEDs under the sequencer
    // 0x1A40: 2 entries - 1 (u16), TRIG_OUT_2 every 2 - 1 (u16), 1 image - 1, repeat.
    EXPECT_EQ(data_of(stream, 0x1A40), bytes({0x01, 0x00, 0x01, 0x00, 0x00, 0x01}));
    EXPECT_EQ(data_of(stream, 0x1A23), bytes({0x03}));     // trigger mode 3: variable exposure
    EXPECT_EQ(data_of(stream, 0x1A33, 0), bytes({0x03}));  // mailbox 3: variable-exposure LUT
    // Entry 0: G0 (the blank ID plane), white, buffer swap; 260 us of 260 us.
    EXPECT_EQ(data_of(stream, 0x1A3F, 0), bytes({0x00, 0x00}));
    EXPECT_EQ(data_of(stream, 0x1A3E, 0),
              bytes({0x00, 0x71, 0x04, 0x00, 0x04, 0x01, 0x00, 0x00, 0x04, 0x01, 0x00, 0x00}));
    // Entry 1: G1, white; 235 us of 235 us.
    EXPECT_EQ(data_of(stream, 0x1A3F, 1), bytes({0x01, 0x00}));
    EXPECT_EQ(data_of(stream, 0x1A3E, 1),
              bytes({0x04, 0x71, 0x00, 0x00, 0xEB, 0x00, 0x00, 0x00, 0xEB, 0x00, 0x00, 0x00}));
    EXPECT_EQ(data_of(stream, 0x1A34), bytes({0x00}));     // image LUT: flash image 0
    EXPECT_TRUE(stream[stream.size() - 2].read);           // the validation status
    EXPECT_EQ(data_of(stream, 0x1A24, 1), bytes({0x02}));  // start last
}

TEST(CommandStream, StandardModeWhenEveryPatternSharesItsTiming) {
    // Without an ID (make_sequence would refuse it: nothing to tell the mode by), built by hand.
    Sequence seq;
    seq.name = "uniform";
    seq.spec = parse_sequence_name("M2L3");
    seq.lines = {{10, 2}, {20, 2}, {30, 2}};
    for (int m = 0; m < 3; ++m) {
        seq.patterns.push_back({fmt::format("D{}", m + 1), Role::Depth, PatternKind::Lines, m, Led::Green, 1000, 1000});
    }
    const Program program = make_program(seq);
    ASSERT_FALSE(program.variable_exposure);
    const auto stream = command_stream(program);
    EXPECT_EQ(commands(stream), (std::vector<std::uint16_t>{0x1A24, 0x1A1B, 0x1A22, 0x1A1D, 0x1A07, 0x1A31, 0x1A29,
                                                            0x1A23, 0x1A33, 0x1A32, 0x1A34, 0x1A33, 0x1A33, 0x1A32,
                                                            0x1A34, 0x1A33, 0x1A1A, 0x1A1A, 0x1A24}));
    EXPECT_EQ(data_of(stream, 0x1A31),
              bytes({0x02, 0x01, 0x02, 0x00}));  // 3 entries, repeat, TRIG_OUT_2 every 3, 1 image
    EXPECT_EQ(data_of(stream, 0x1A29), bytes({0xE8, 0x03, 0x00, 0x00, 0xE8, 0x03, 0x00, 0x00}));
    EXPECT_EQ(data_of(stream, 0x1A23), bytes({0x01}));
    // Green, 1-bit patterns G0, G1, G2; buffer swap on the first.
    EXPECT_EQ(data_of(stream, 0x1A34, 0), bytes({0x00, 0x21, 0x04, 0x04, 0x21, 0x00, 0x08, 0x21, 0x00}));
}

TEST(Program, ModeFourSharesPlanesAcrossColours) {
    const Program program = make_program(make_sequence(parse_sequence_name("M4L23")));
    EXPECT_EQ(program.lut.size(), 70u);
    EXPECT_EQ(program.images.size(), 1u);  // ID + 23 lines = 24 planes, shown three times
    EXPECT_EQ(program.lut[1].pattern_number, program.lut[24].pattern_number);
    EXPECT_EQ(program.lut[24].led, Led::Green);
}

TEST(Program, TooManyEntriesForTheModeAreRefused) {
    Sequence seq;
    seq.name = "long";
    for (int i = 0; i < 129; ++i)
        seq.patterns.push_back({fmt::format("P{}", i), Role::Colour, PatternKind::Solid, -1, Led::Red, 500, 500});
    try {
        make_program(seq);
        FAIL();
    } catch (const SequenceError& e) {
        EXPECT_NE(std::string(e.what()).find("129 LUT entries"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("(1 too many)"), std::string::npos) << e.what();
    }
}

TEST(Upload, WithoutADeviceTheErrorSaysWhatToDo) {
    if (device_connected()) GTEST_SKIP() << "a LightCrafter 4500 is connected: not reprogramming it from a test";
    try {
        upload(command_stream(make_program(make_sequence(parse_sequence_name("M1")))));
        FAIL() << "expected no device";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no LightCrafter 4500 found"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace ergbd::pattern::lcr4500
