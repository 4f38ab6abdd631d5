#include "ergbd/pattern/lightcrafter.hpp"

#include <chrono>
#include <stdexcept>
#include <string_view>
#include <thread>
#include <unordered_map>

#include <fmt/format.h>
#include <hidapi.h>

#include "ergbd/pattern/render.hpp"

namespace ergbd::pattern::lcr4500 {
namespace {

// Commands (CMD2 << 8 | CMD3), from TI's DLPC350 API.
constexpr std::uint16_t kValidate = 0x1A1A;
constexpr std::uint16_t kDisplayMode = 0x1A1B;
constexpr std::uint16_t kPatternSource = 0x1A22;
constexpr std::uint16_t kTriggerMode = 0x1A23;
constexpr std::uint16_t kSequenceStartStop = 0x1A24;
constexpr std::uint16_t kExposurePeriod = 0x1A29;
constexpr std::uint16_t kPatternConfig = 0x1A31;
constexpr std::uint16_t kMailboxAddress = 0x1A32;
constexpr std::uint16_t kMailboxOpen = 0x1A33;
constexpr std::uint16_t kMailboxData = 0x1A34;
constexpr std::uint16_t kVarExpMailboxData = 0x1A3E;
constexpr std::uint16_t kVarExpMailboxAddress = 0x1A3F;
constexpr std::uint16_t kVarExpPatternConfig = 0x1A40;

constexpr std::uint8_t kFlagWrite = 0x40;  // write, reply (ACK) wanted
constexpr std::uint8_t kFlagRead = 0xC0;
constexpr std::uint8_t kReplyNack = 0x20;

constexpr std::uint16_t kLedEnable = 0x1A07;
constexpr std::uint16_t kTrigOut1 = 0x1A1D;
constexpr std::uint8_t kTrigDelayZero = 0xBB;  // delays count 107.2 ns steps from 0xBB = 0 us

using L = Dlpc350Limits;

// Which byte of a BGR pixel, and which bit of it, holds pattern number p (0-7 green, 8-15 red, 16-23 blue).
constexpr int channel_of(int p) {
    return p < 8 ? 1 : p < 16 ? 2 : 0;
}

void put_u16(std::vector<std::uint8_t>& v, std::uint32_t x) {
    v.push_back(static_cast<std::uint8_t>(x));
    v.push_back(static_cast<std::uint8_t>(x >> 8));
}
void put_u32(std::vector<std::uint8_t>& v, std::uint32_t x) {
    put_u16(v, x);
    put_u16(v, x >> 16);
}

// TI's API sends a 2-entry image LUT in reverse order, and its GUI reads it back swapped: follow it.
std::vector<std::uint8_t> image_lut_bytes(const std::vector<int>& image_lut) {
    std::vector<std::uint8_t> bytes(image_lut.begin(), image_lut.end());
    if (bytes.size() == 2) std::swap(bytes[0], bytes[1]);
    return bytes;
}

}  // namespace

std::uint32_t LutEntry::word() const {
    return (static_cast<std::uint32_t>(trigger_type) & 0x3) |
           ((static_cast<std::uint32_t>(pattern_number) & 0x3F) << 2) |
           ((static_cast<std::uint32_t>(bit_depth) & 0xF) << 8) | ((static_cast<std::uint32_t>(led) & 0x7) << 12) |
           (std::uint32_t{invert} << 16) | (std::uint32_t{insert_black} << 17) | (std::uint32_t{buffer_swap} << 18) |
           (std::uint32_t{trig_out_prev} << 19);
}

std::vector<cv::Mat3b> pack_bit_planes(const std::vector<cv::Mat1b>& planes) {
    std::vector<cv::Mat3b> images;
    for (std::size_t k = 0; k < planes.size(); ++k) {
        const cv::Mat1b& plane = planes[k];
        CV_Assert(plane.rows == Dmd::kRows && plane.cols == Dmd::kColumns);
        if (k % Dlpc350Limits::kPatternsPerImage == 0)
            images.emplace_back(Dmd::kRows, Dmd::kColumns, cv::Vec3b(0, 0, 0));
        cv::Mat3b& image = images.back();
        const int p = static_cast<int>(k % Dlpc350Limits::kPatternsPerImage);
        const int channel = channel_of(p);
        const auto bit = static_cast<unsigned char>(1u << (p % 8));
        for (int r = 0; r < plane.rows; ++r) {
            const unsigned char* src = plane.ptr<unsigned char>(r);
            cv::Vec3b* dst = image.ptr<cv::Vec3b>(r);
            for (int c = 0; c < plane.cols; ++c) {
                if (src[c] != 0) dst[c][channel] = static_cast<unsigned char>(dst[c][channel] | bit);
            }
        }
    }
    return images;
}

cv::Mat1b unpack_bit_plane(const cv::Mat3b& image, int pattern_number) {
    cv::Mat1b plane(image.rows, image.cols);
    const int channel = channel_of(pattern_number);
    const int bit = pattern_number % 8;
    for (int r = 0; r < image.rows; ++r) {
        for (int c = 0; c < image.cols; ++c) plane(r, c) = ((image(r, c)[channel] >> bit) & 1) ? 255 : 0;
    }
    return plane;
}

Program make_program(const Sequence& seq) {
    Program program;
    // One plane per distinct image: in mode 4 the red, green and blue passes show the same planes.
    std::vector<cv::Mat1b> planes;
    std::unordered_multimap<std::size_t, int> by_hash;
    std::vector<int> plane_of;
    for (int p = 0; p < static_cast<int>(seq.patterns.size()); ++p) {
        cv::Mat1b img = render_native(seq, p);
        const std::size_t hash =
            std::hash<std::string_view>{}(std::string_view(reinterpret_cast<const char*>(img.data), img.total()));
        int found = -1;
        for (auto [it, end] = by_hash.equal_range(hash); it != end; ++it) {
            if (cv::countNonZero(planes[static_cast<std::size_t>(it->second)] != img) == 0) found = it->second;
        }
        if (found < 0) {
            found = static_cast<int>(planes.size());
            by_hash.emplace(hash, found);
            planes.push_back(std::move(img));
        }
        plane_of.push_back(found);
    }
    program.images = pack_bit_planes(planes);

    const Pattern& first = seq.patterns.front();
    program.variable_exposure = std::any_of(seq.patterns.begin(), seq.patterns.end(), [&](const Pattern& p) {
        return p.exposure_us != first.exposure_us || p.period_us != first.period_us;
    });
    program.exposure_us = first.exposure_us;
    program.period_us = first.period_us;
    int current_image = -1;
    for (std::size_t p = 0; p < seq.patterns.size(); ++p) {
        const Pattern& pattern = seq.patterns[p];
        LutEntry e;
        e.trigger_type = 0;  // internal: each pattern starts after the previous one's period
        e.pattern_number = plane_of[p] % Dlpc350Limits::kPatternsPerImage;
        e.image = plane_of[p] / Dlpc350Limits::kPatternsPerImage;
        e.led = pattern.led;
        e.exposure_us = pattern.exposure_us;
        e.period_us = pattern.period_us;
        e.insert_black = pattern.period_us > pattern.exposure_us;  // dark time after the exposure (> 230 us)
        e.buffer_swap = e.image != current_image;
        if (e.buffer_swap) {
            program.image_lut.push_back(e.image);
            current_image = e.image;
        }
        program.lut.push_back(e);
    }
    program.patterns_per_trig_out2 = static_cast<int>(program.lut.size());

    const int max_entries = program.variable_exposure ? L::kMaxVarExpLutEntries : L::kMaxLutEntries;
    const int max_images = program.variable_exposure ? L::kMaxVarExpImages : L::kMaxImages;
    const char* mode = program.variable_exposure ? "variable-exposure" : "standard";
    if (static_cast<int>(program.lut.size()) > max_entries) {
        throw SequenceError(fmt::format("{} needs {} LUT entries: the DLPC350's {} pattern mode holds {} ({} too many)",
                                        seq.name, program.lut.size(), mode, max_entries,
                                        program.lut.size() - static_cast<std::size_t>(max_entries)));
    }
    if (static_cast<int>(program.image_lut.size()) > max_images) {
        throw SequenceError(fmt::format("{} needs {} image loads: the DLPC350's {} pattern mode holds {} ({} too many)",
                                        seq.name, program.image_lut.size(), mode, max_images,
                                        program.image_lut.size() - static_cast<std::size_t>(max_images)));
    }
    if (!program.variable_exposure && program.patterns_per_trig_out2 > 256) {
        throw SequenceError("TRIG_OUT_2 counts at most 256 patterns in the standard mode");
    }
    return program;
}

HidMessage make_message(std::string what, std::uint16_t command, std::vector<std::uint8_t> data, bool read,
                        std::uint8_t sequence) {
    HidMessage m{std::move(what), command, std::move(data), read, {}};
    // The length counts the two command bytes and the data; messages longer than one report continue with raw
    // bytes in the reports that follow.
    std::vector<std::uint8_t> bytes{read ? kFlagRead : kFlagWrite, read ? std::uint8_t{0} : sequence};
    put_u16(bytes, static_cast<std::uint32_t>(m.data.size() + 2));
    put_u16(bytes, command);
    bytes.insert(bytes.end(), m.data.begin(), m.data.end());
    for (std::size_t at = 0; at < bytes.size(); at += kReportBytes) {
        std::array<std::uint8_t, kReportBytes> report{};
        std::copy(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                  bytes.begin() + static_cast<std::ptrdiff_t>(std::min(bytes.size(), at + kReportBytes)),
                  report.begin());
        m.reports.push_back(report);
    }
    return m;
}

std::vector<HidMessage> command_stream(const Program& program) {
    std::vector<HidMessage> s;
    std::uint8_t sequence = 0;
    auto write = [&](std::string what, std::uint16_t command, std::vector<std::uint8_t> data) {
        s.push_back(make_message(std::move(what), command, std::move(data), false, sequence++));
    };
    const auto n = static_cast<std::uint32_t>(program.lut.size());
    const auto images = static_cast<std::uint32_t>(program.image_lut.size());
    const auto trig2 = static_cast<std::uint32_t>(program.patterns_per_trig_out2);
    write("stop the sequence", kSequenceStartStop, {0});
    write("display mode: pattern sequence", kDisplayMode, {1});
    write("pattern source: flash", kPatternSource, {3});
    // TRIG_OUT_1 high during each exposure, with no delay, as the sequencer's timeline assumes; LEDs by the LUT.
    write("TRIG_OUT_1: not inverted, no rising or falling delay", kTrigOut1, {0, kTrigDelayZero, kTrigDelayZero});
    write("LED enable: sequencer control", kLedEnable, {0x08});
    if (program.variable_exposure) {
        std::vector<std::uint8_t> config;
        put_u16(config, n - 1);
        put_u16(config, trig2 - 1);
        config.push_back(static_cast<std::uint8_t>(images - 1));
        config.push_back(1);  // repeat
        write(fmt::format("variable-exposure configuration: {} entries, TRIG_OUT_2 every {}, {} images, repeat", n,
                          trig2, images),
              kVarExpPatternConfig, config);
        write("trigger mode 3: variable exposure, internal trigger", kTriggerMode, {3});
        write("open the mailbox: variable-exposure pattern LUT", kMailboxOpen, {3});
        for (std::uint32_t i = 0; i < n; ++i) {
            const LutEntry& e = program.lut[i];
            std::vector<std::uint8_t> address;
            put_u16(address, i);
            write(fmt::format("mailbox address {}", i), kVarExpMailboxAddress, address);
            std::vector<std::uint8_t> entry;
            put_u32(entry, e.word());
            put_u32(entry, static_cast<std::uint32_t>(e.exposure_us));
            put_u32(entry, static_cast<std::uint32_t>(e.period_us));
            write(fmt::format("LUT entry {}: pattern {} of image {}, {} LED, {} us of {} us", i, e.pattern_number,
                              e.image, led_name(e.led), e.exposure_us, e.period_us),
                  kVarExpMailboxData, entry);
        }
        write("close the mailbox", kMailboxOpen, {0});
        write("open the mailbox: image LUT", kMailboxOpen, {1});
        write("mailbox address 0", kVarExpMailboxAddress, {0, 0});
    } else {
        write(
            fmt::format("pattern configuration: {} entries, repeat, TRIG_OUT_2 every {}, {} images", n, trig2, images),
            kPatternConfig,
            {static_cast<std::uint8_t>(n - 1), 1, static_cast<std::uint8_t>(trig2 - 1),
             static_cast<std::uint8_t>(images - 1)});
        std::vector<std::uint8_t> timing;
        put_u32(timing, static_cast<std::uint32_t>(program.exposure_us));
        put_u32(timing, static_cast<std::uint32_t>(program.period_us));
        write(fmt::format("exposure {} us, period {} us", program.exposure_us, program.period_us), kExposurePeriod,
              timing);
        write("trigger mode 1: internal trigger", kTriggerMode, {1});
        write("open the mailbox: pattern LUT", kMailboxOpen, {2});
        write("mailbox address 0", kMailboxAddress, {0});
        std::vector<std::uint8_t> lut;
        for (const LutEntry& e : program.lut) {
            const std::uint32_t w = e.word();
            for (int b = 0; b < 3; ++b) lut.push_back(static_cast<std::uint8_t>(w >> (8 * b)));
        }
        write(fmt::format("pattern LUT: {} entries", n), kMailboxData, lut);
        write("close the mailbox", kMailboxOpen, {0});
        write("open the mailbox: image LUT", kMailboxOpen, {1});
        write("mailbox address 0", kMailboxAddress, {0});
    }
    write(fmt::format("image LUT: {} entries", images), kMailboxData, image_lut_bytes(program.image_lut));
    write("close the mailbox", kMailboxOpen, {0});
    write("validate the sequence", kValidate, {0});
    s.push_back(make_message("read the validation status (until bit 7 clears)", kValidate, {}, true, 0));
    write("start the sequence", kSequenceStartStop, {2});
    return s;
}

bool device_connected() {
    if (hid_init() != 0) return false;
    hid_device_info* found = hid_enumerate(kUsbVendorId, kUsbProductId);
    const bool any = found != nullptr;
    hid_free_enumeration(found);
    hid_exit();
    return any;
}

void upload(const std::vector<HidMessage>& stream) {
    if (hid_init() != 0) throw std::runtime_error("hidapi could not start");
    hid_device* device = hid_open(kUsbVendorId, kUsbProductId, nullptr);
    if (device == nullptr) {
        hid_exit();
        throw std::runtime_error(
            fmt::format("no LightCrafter 4500 found on USB (vendor {:04x}, product {:04x}): connect and power it, and "
                        "let this user "
                        "open /dev/hidraw* (a udev rule); --dry-run prints the bytes instead",
                        kUsbVendorId, kUsbProductId));
    }
    auto fail = [&](const std::string& message) {
        hid_close(device);
        hid_exit();
        throw std::runtime_error(message);
    };
    auto send = [&](const HidMessage& m) {
        for (const auto& report : m.reports) {
            std::array<unsigned char, kReportBytes + 1> out{};  // report id 0, then the report
            std::copy(report.begin(), report.end(), out.begin() + 1);
            if (hid_write(device, out.data(), out.size()) < 0) fail(fmt::format("USB write failed: {}", m.what));
        }
    };
    auto receive = [&](const HidMessage& m) {
        std::array<unsigned char, kReportBytes> reply{};
        if (hid_read_timeout(device, reply.data(), reply.size(), 2000) <= 0) {
            fail(fmt::format("no answer from the LightCrafter to '{}'", m.what));
        }
        if ((reply[0] & kReplyNack) != 0) {
            fail(fmt::format("the LightCrafter refused '{}' (command {:04x})", m.what, m.command));
        }
        return reply;
    };
    for (const HidMessage& m : stream) {
        if (!m.read) {
            send(m);
            receive(m);
            continue;
        }
        for (int attempt = 0;; ++attempt) {  // the validation status: poll until it is ready
            send(m);
            const auto reply = receive(m);
            const std::uint8_t status = reply[4];
            if ((status & 0x80) == 0) {
                if ((status & 0x01) != 0) fail("the LightCrafter says an exposure or period is invalid");
                if ((status & 0x02) != 0) fail("the LightCrafter says a pattern number is invalid");
                break;
            }
            if (attempt == 200) fail("the LightCrafter did not finish validating the sequence");
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    }
    hid_close(device);
    hid_exit();
}

}  // namespace ergbd::pattern::lcr4500
