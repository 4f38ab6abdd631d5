#include "ergbd/pattern/lightcrafter.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <numeric>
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
constexpr std::uint16_t kLedCurrent = 0x0B01;
constexpr std::uint16_t kVersion = 0x0205;
constexpr std::uint16_t kHardwareStatus = 0x1A0A;
constexpr std::uint16_t kMainStatus = 0x1A0C;
constexpr std::uint16_t kImagesInFlash = 0x1A42;
constexpr std::uint16_t kFirmwareTag = 0x1AFF;
constexpr std::size_t kReplyData = 4;  // a reply's data follows its flags, sequence and length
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

namespace {

// Where each of a sequence's planes is in the flash: its image and its pattern number there.
struct PlaneSlot {
    int image = 0;
    int number = 0;
};

// Each plane of the sequence once, in plane order, rendered from the first pattern that shows it.
std::vector<cv::Mat1b> render_planes(const Sequence& seq, const std::vector<int>& plane_of) {
    std::vector<cv::Mat1b> planes;
    for (int p = 0; p < static_cast<int>(seq.patterns.size()); ++p) {
        if (plane_of[static_cast<std::size_t>(p)] == static_cast<int>(planes.size()))
            planes.push_back(render_native(seq, p));
    }
    return planes;
}

// The LUT and image LUT of a sequence whose planes lie where `slots` says; checked against the mode's limits.
Program program_for(const Sequence& seq, const std::vector<int>& plane_of, const std::vector<PlaneSlot>& slots) {
    Program program;
    const Pattern& first = seq.patterns.front();
    program.variable_exposure = std::any_of(seq.patterns.begin(), seq.patterns.end(), [&](const Pattern& p) {
        return p.exposure_us != first.exposure_us || p.period_us != first.period_us;
    });
    program.exposure_us = first.exposure_us;
    program.period_us = first.period_us;
    int current_image = -1;
    for (std::size_t p = 0; p < seq.patterns.size(); ++p) {
        const Pattern& pattern = seq.patterns[p];
        const PlaneSlot& slot = slots[static_cast<std::size_t>(plane_of[p])];
        LutEntry e;
        e.trigger_type = 0;  // internal: each pattern starts after the previous one's period
        e.pattern_number = slot.number;
        e.image = slot.image;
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
    program.led_current = seq.spec.led_current;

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

bool same_plane(const cv::Mat1b& a, const cv::Mat1b& b) {
    return cv::countNonZero(a != b) == 0;
}

}  // namespace

Program make_program(const Sequence& seq) {
    const std::vector<int> plane_of = plane_of_patterns(seq.patterns);
    const std::vector<cv::Mat1b> planes = render_planes(seq, plane_of);
    std::vector<PlaneSlot> slots;
    for (int k = 0; k < static_cast<int>(planes.size()); ++k) {
        slots.push_back({k / L::kPatternsPerImage, k % L::kPatternsPerImage});
    }
    Program program = program_for(seq, plane_of, slots);
    program.images = pack_bit_planes(planes);
    return program;
}

FlashSet make_flash_set(const std::vector<Sequence>& sequences) {
    // Every distinct plane once (by its mirrors), and which of them each sequence shows.
    std::vector<cv::Mat1b> planes;
    std::unordered_multimap<std::size_t, int> by_hash;
    std::vector<std::vector<int>> plane_of(sequences.size()), global(sequences.size());
    for (std::size_t s = 0; s < sequences.size(); ++s) {
        plane_of[s] = plane_of_patterns(sequences[s].patterns);
        for (cv::Mat1b& plane : render_planes(sequences[s], plane_of[s])) {
            const std::size_t hash = std::hash<std::string_view>{}(
                std::string_view(reinterpret_cast<const char*>(plane.data), plane.total()));
            int found = -1;
            for (auto [it, end] = by_hash.equal_range(hash); it != end && found < 0; ++it) {
                if (same_plane(planes[static_cast<std::size_t>(it->second)], plane)) found = it->second;
            }
            if (found < 0) {
                found = static_cast<int>(planes.size());
                by_hash.emplace(hash, found);
                planes.push_back(std::move(plane));
            }
            global[s].push_back(found);
        }
    }

    // The images, as lists of planes, 24 at most; the largest sequences placed first. Each keeps to as few images
    // as its planes need, and at least the two the controller preloads: it takes the images that hold most of its
    // planes, puts the rest where those have room (or in one more image while it has fewer), and when they do not
    // fit gets copies in images of its own, which the sequences after it may share.
    std::vector<std::vector<int>> images;
    std::vector<std::vector<PlaneSlot>> copies(planes.size());  // every image a plane is in
    std::vector<std::vector<PlaneSlot>> slots(sequences.size());
    std::vector<std::size_t> order(sequences.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return global[a].size() > global[b].size(); });
    for (const std::size_t s : order) {
        const std::vector<int>& need = global[s];
        const int limit = std::max(L::kPreloadedImages,
                                   (static_cast<int>(need.size()) + L::kPatternsPerImage - 1) / L::kPatternsPerImage);
        const auto in = [&copies](int g, int image) {
            const auto& c = copies[static_cast<std::size_t>(g)];
            return std::any_of(c.begin(), c.end(), [image](const PlaneSlot& p) { return p.image == image; });
        };
        // The images that hold most of its planes, greedily.
        std::vector<int> chosen;
        std::vector<bool> covered(need.size(), false);
        while (static_cast<int>(chosen.size()) < limit) {
            int best = -1, best_count = 0;
            for (int image = 0; image < static_cast<int>(images.size()); ++image) {
                if (std::find(chosen.begin(), chosen.end(), image) != chosen.end()) continue;
                int n = 0;
                for (std::size_t k = 0; k < need.size(); ++k) n += !covered[k] && in(need[k], image);
                if (n > best_count) best = image, best_count = n;
            }
            if (best < 0) break;
            chosen.push_back(best);
            for (std::size_t k = 0; k < need.size(); ++k) covered[k] = covered[k] || in(need[k], best);
        }
        // The rest where the chosen images have room, or in one more image (one with room, else a new one).
        std::vector<std::pair<std::size_t, int>> planned;  // plane k of the sequence, into image
        std::map<int, int> planned_in;
        int next_new = static_cast<int>(images.size());
        const auto has_room = [&](int i) {  // i may be an image not made yet
            const int held =
                i < static_cast<int>(images.size()) ? static_cast<int>(images[static_cast<std::size_t>(i)].size()) : 0;
            return held + planned_in[i] < L::kPatternsPerImage;
        };
        bool fits = true;
        for (std::size_t k = 0; k < need.size() && fits; ++k) {
            if (covered[k]) continue;
            auto image = std::find_if(chosen.begin(), chosen.end(), has_room);
            if (image == chosen.end()) {
                if (static_cast<int>(chosen.size()) == limit) {
                    fits = false;
                    break;
                }
                int other = 0;
                while (other < static_cast<int>(images.size()) &&
                       (std::find(chosen.begin(), chosen.end(), other) != chosen.end() || !has_room(other)))
                    ++other;
                chosen.push_back(other < static_cast<int>(images.size()) ? other : next_new++);
                image = chosen.end() - 1;
            }
            planned.emplace_back(k, *image);
            ++planned_in[*image];
        }
        const auto put = [&](int g, int image) {
            if (image >= static_cast<int>(images.size())) images.resize(static_cast<std::size_t>(image) + 1);
            auto& list = images[static_cast<std::size_t>(image)];
            list.push_back(g);
            copies[static_cast<std::size_t>(g)].push_back({image, static_cast<int>(list.size()) - 1});
        };
        std::vector<PlaneSlot> mine(need.size());
        if (fits) {
            for (const auto& [k, image] : planned) put(need[k], image);
            for (std::size_t k = 0; k < need.size(); ++k) {
                for (const PlaneSlot& c : copies[static_cast<std::size_t>(need[k])]) {
                    if (std::find(chosen.begin(), chosen.end(), c.image) != chosen.end()) mine[k] = c;
                }
            }
        } else {  // its own images, its planes in its order
            int image = static_cast<int>(images.size()) - 1;
            for (std::size_t k = 0; k < need.size(); ++k) {
                if (k % static_cast<std::size_t>(L::kPatternsPerImage) == 0) ++image;
                put(need[k], image);
                mine[k] = copies[static_cast<std::size_t>(need[k])].back();
            }
        }
        slots[s] = std::move(mine);
    }

    FlashSet set;
    for (const auto& image : images) {
        std::vector<cv::Mat1b> in_order;
        for (const int g : image) in_order.push_back(planes[static_cast<std::size_t>(g)]);
        set.images.push_back(pack_bit_planes(in_order).front());
    }
    for (std::size_t s = 0; s < sequences.size(); ++s) {
        set.programs.push_back(program_for(sequences[s], plane_of[s], slots[s]));
    }
    return set;
}

HidMessage make_message(std::string what, std::uint16_t command, std::vector<std::uint8_t> data, bool read,
                        std::uint8_t sequence, Expect expect) {
    HidMessage m{
        std::move(what), command, std::move(data), read, read && expect == Expect::Ack ? Expect::Reply : expect, {}};
    // The length counts the two command bytes and the data; messages longer than one report continue with raw
    // bytes in the reports that follow.
    std::vector<std::uint8_t> bytes{read ? kFlagRead : kFlagWrite, read ? std::uint8_t{0} : sequence};
    put_u16(bytes, static_cast<std::uint32_t>(m.data.size() + 2));
    put_u16(bytes, command);
    bytes.insert(bytes.end(), m.data.begin(), m.data.end());
    for (std::size_t at = 0; at < bytes.size(); at += kReportBytes) {
        Report report{};
        std::copy(bytes.begin() + static_cast<std::ptrdiff_t>(at),
                  bytes.begin() + static_cast<std::ptrdiff_t>(std::min(bytes.size(), at + kReportBytes)),
                  report.begin());
        m.reports.push_back(report);
    }
    return m;
}

namespace {

// Writes the messages of a stream in order, numbering them; reads (the read-backs) carry sequence 0.
class StreamWriter {
public:
    void write(std::string what, std::uint16_t command, std::vector<std::uint8_t> data) {
        stream.push_back(make_message(std::move(what), command, std::move(data), false, sequence_++));
    }
    void check(std::string what, std::uint16_t command, Expect expect) {
        stream.push_back(make_message(std::move(what), command, {}, true, 0, expect));
    }
    std::vector<HidMessage> stream;

private:
    std::uint8_t sequence_ = 0;
};

void stop(StreamWriter& w) {
    w.write("stop the sequence", kSequenceStartStop, {0});
    w.check("read the sequence state (until stopped; the stop again if not)", kSequenceStartStop, Expect::Stopped);
}

void led_current(StreamWriter& w, const Program& program) {
    if (const auto& c = program.led_current) {
        w.write(fmt::format("LED current: red {}, green {}, blue {} (sent as 255 - value)", (*c)[0], (*c)[1], (*c)[2]),
                kLedCurrent, led_current_bytes(*c));
    }
}

// The program itself: its configuration, trigger mode, pattern LUT and image LUT; validated, then started.
void program_and_start(StreamWriter& w, const Program& program) {
    const auto n = static_cast<std::uint32_t>(program.lut.size());
    const auto images = static_cast<std::uint32_t>(program.image_lut.size());
    const auto trig2 = static_cast<std::uint32_t>(program.patterns_per_trig_out2);
    if (program.variable_exposure) {
        std::vector<std::uint8_t> config;
        put_u16(config, n - 1);
        put_u16(config, trig2 - 1);
        config.push_back(static_cast<std::uint8_t>(images - 1));
        config.push_back(1);  // repeat
        w.write(fmt::format("variable-exposure configuration: {} entries, TRIG_OUT_2 every {}, {} images, repeat", n,
                            trig2, images),
                kVarExpPatternConfig, config);
        w.write("trigger mode 3: variable exposure, internal trigger", kTriggerMode, {3});
        w.write("open the mailbox: variable-exposure pattern LUT", kMailboxOpen, {3});
        for (std::uint32_t i = 0; i < n; ++i) {
            const LutEntry& e = program.lut[i];
            std::vector<std::uint8_t> address;
            put_u16(address, i);
            w.write(fmt::format("mailbox address {}", i), kVarExpMailboxAddress, address);
            std::vector<std::uint8_t> entry;
            put_u32(entry, e.word());
            put_u32(entry, static_cast<std::uint32_t>(e.exposure_us));
            put_u32(entry, static_cast<std::uint32_t>(e.period_us));
            w.write(fmt::format("LUT entry {}: pattern {} of image {}, {} LED, {} us of {} us", i, e.pattern_number,
                                e.image, led_name(e.led), e.exposure_us, e.period_us),
                    kVarExpMailboxData, entry);
        }
        w.write("close the mailbox", kMailboxOpen, {0});
        w.write("open the mailbox: image LUT", kMailboxOpen, {1});
        w.write("mailbox address 0", kVarExpMailboxAddress, {0, 0});
    } else {
        w.write(
            fmt::format("pattern configuration: {} entries, repeat, TRIG_OUT_2 every {}, {} images", n, trig2, images),
            kPatternConfig,
            {static_cast<std::uint8_t>(n - 1), 1, static_cast<std::uint8_t>(trig2 - 1),
             static_cast<std::uint8_t>(images - 1)});
        std::vector<std::uint8_t> timing;
        put_u32(timing, static_cast<std::uint32_t>(program.exposure_us));
        put_u32(timing, static_cast<std::uint32_t>(program.period_us));
        w.write(fmt::format("exposure {} us, period {} us", program.exposure_us, program.period_us), kExposurePeriod,
                timing);
        w.write("trigger mode 1: internal trigger", kTriggerMode, {1});
        w.write("open the mailbox: pattern LUT", kMailboxOpen, {2});
        w.write("mailbox address 0", kMailboxAddress, {0});
        std::vector<std::uint8_t> lut;
        for (const LutEntry& e : program.lut) {
            const std::uint32_t word = e.word();
            for (int b = 0; b < 3; ++b) lut.push_back(static_cast<std::uint8_t>(word >> (8 * b)));
        }
        w.write(fmt::format("pattern LUT: {} entries", n), kMailboxData, lut);
        w.write("close the mailbox", kMailboxOpen, {0});
        w.write("open the mailbox: image LUT", kMailboxOpen, {1});
        w.write("mailbox address 0", kMailboxAddress, {0});
    }
    w.write(fmt::format("image LUT: {} entries", images), kMailboxData, image_lut_bytes(program.image_lut));
    w.write("close the mailbox", kMailboxOpen, {0});
    w.write("validate the sequence", kValidate, {0});
    w.check("read the validation status (until bit 7 clears)", kValidate, Expect::Validated);
    w.write("start the sequence", kSequenceStartStop, {2});
}

}  // namespace

std::vector<HidMessage> command_stream(const Program& program) {
    StreamWriter w;
    stop(w);
    w.write("display mode: pattern sequence", kDisplayMode, {1});
    w.check("read the display mode (until pattern mode; the mode again if not)", kDisplayMode, Expect::PatternMode);
    w.write("pattern source: flash", kPatternSource, {3});
    // TRIG_OUT_1 high during each exposure, with no delay, as the sequencer's timeline assumes; LEDs by the LUT.
    w.write("TRIG_OUT_1: not inverted, no rising or falling delay", kTrigOut1, {0, kTrigDelayZero, kTrigDelayZero});
    w.write("LED enable: sequencer control", kLedEnable, {0x08});
    led_current(w, program);
    program_and_start(w, program);
    return std::move(w.stream);
}

std::vector<HidMessage> switch_stream(const Program& program) {
    StreamWriter w;
    stop(w);
    led_current(w, program);
    program_and_start(w, program);
    return std::move(w.stream);
}

SwitchCost switch_cost(const std::vector<HidMessage>& stream, const Program& from, const Program& to,
                       const SwitchTiming& timing) {
    SwitchCost cost;
    for (const HidMessage& m : stream) {
        // Each message's reports out, then its answer (a write's ACK, a read's data) back.
        cost.reports += static_cast<int>(m.reports.size()) + 1;
    }
    cost.usb = timing.report * cost.reports;
    cost.stop = timing.stop;
    cost.validation = timing.validation;
    std::vector<int> loaded(from.image_lut.begin(), from.image_lut.end());
    for (const int image : to.image_lut) {
        if (std::find(loaded.begin(), loaded.end(), image) != loaded.end()) continue;
        loaded.push_back(image);
        ++cost.images_loaded;
    }
    cost.images = timing.image_load * cost.images_loaded;
    return cost;
}

SwitchCost switch_cost(const FlashSet& flash, int from, int to, const SwitchTiming& timing) {
    const Program& a = flash.programs.at(static_cast<std::size_t>(from));
    const Program& b = flash.programs.at(static_cast<std::size_t>(to));
    return switch_cost(switch_stream(b), a, b, timing);
}

SwitchCost led_current_cost(const SwitchTiming& timing) {
    SwitchCost c;
    c.reports = 2;
    c.usb = 2 * timing.report;
    return c;
}

std::vector<std::uint8_t> led_current_bytes(const std::array<int, 3>& current) {
    std::vector<std::uint8_t> bytes;
    for (const int c : current) {
        if (c < 0 || c > 255) throw std::invalid_argument(fmt::format("LED current {}: expected 0 to 255", c));
        bytes.push_back(static_cast<std::uint8_t>(255 - c));
    }
    return bytes;
}

std::vector<std::string> validation_messages(std::uint8_t status) {
    // The wording of TI's LightCrafter 4500 GUI and DLP SDK for each bit.
    static constexpr std::array<const char*, 5> kBits{
        "exposure or frame period out of range",
        "a pattern number in the LUT is invalid",
        "warning: a continued TRIG_OUT_1 overlaps a black vector",
        "warning: a black vector is missing where the exposure is shorter than the period",
        "warning: the frame period and the exposure differ by less than 230 us",
    };
    std::vector<std::string> out;
    for (std::size_t b = 0; b < kBits.size(); ++b) {
        if ((status >> b) & 1u) out.emplace_back(kBits[b]);
    }
    return out;
}

namespace {

class UsbLink final : public Link {
public:
    explicit UsbLink(hid_device* device) : device_(device) {}
    ~UsbLink() override {
        hid_close(device_);
        hid_exit();
    }
    UsbLink(const UsbLink&) = delete;
    UsbLink& operator=(const UsbLink&) = delete;

    void send(const Report& report) override {
        std::array<unsigned char, kReportBytes + 1> out{};  // report id 0, then the report
        std::copy(report.begin(), report.end(), out.begin() + 1);
        if (hid_write(device_, out.data(), out.size()) < 0)
            throw std::runtime_error("USB write to the LightCrafter failed");
    }
    std::optional<Report> receive(std::chrono::milliseconds timeout) override {
        Report reply{};
        if (hid_read_timeout(device_, reply.data(), reply.size(), static_cast<int>(timeout.count())) <= 0) return {};
        return reply;
    }
    void wait(std::chrono::milliseconds time) override { std::this_thread::sleep_for(time); }

private:
    hid_device* device_;
};

// One message at a time over a link: its reports out, its answer checked.
class Session {
public:
    Session(Link& link, const Timing& timing) : link_(link), timing_(timing) {}

    Report exchange(const HidMessage& m) {
        for (const Report& report : m.reports) link_.send(report);
        const auto reply = link_.receive(timing_.reply_timeout);
        if (!reply) throw std::runtime_error(fmt::format("no answer from the LightCrafter to '{}'", m.what));
        if (((*reply)[0] & kReplyNack) != 0) {
            throw std::runtime_error(fmt::format("the LightCrafter refused '{}' (command {:04x})", m.what, m.command));
        }
        return *reply;
    }
    // Reads until `done` says the reply shows the state; between reads it waits and re-sends `again`.
    template <class Done>
    void confirm(const HidMessage& read, const HidMessage* again, Done done, int& sends) {
        for (int attempt = 1;; ++attempt) {
            link_.wait(timing_.settle);
            if (done(exchange(read)[kReplyData])) return;
            if (attempt == timing_.attempts) {
                throw std::runtime_error(fmt::format("the LightCrafter did not take '{}': {} reads of '{}'",
                                                     again ? again->what : read.what, attempt, read.what));
            }
            if (again) {
                exchange(*again);
                ++sends;
            }
        }
    }

private:
    Link& link_;
    const Timing& timing_;
};

}  // namespace

UploadReport upload(Link& link, const std::vector<HidMessage>& stream, const Timing& timing) {
    UploadReport report;
    Session session(link, timing);
    const HidMessage* last_write = nullptr;
    int mode_sends = 0;
    for (const HidMessage& m : stream) {
        switch (m.expect) {
            case Expect::Ack:
                session.exchange(m);
                last_write = &m;
                if (m.command == kSequenceStartStop && !m.data.empty() && m.data[0] == 0) report.stop_sends = 1;
                break;
            case Expect::Reply:
                session.exchange(m);
                break;
            case Expect::Stopped:
                session.confirm(
                    m, last_write, [](std::uint8_t state) { return state == 0; }, report.stop_sends);
                break;
            case Expect::PatternMode:
                session.confirm(
                    m, last_write, [](std::uint8_t mode) { return mode != 0; }, mode_sends);
                break;
            case Expect::Validated: {
                std::chrono::milliseconds waited{0};
                for (;;) {
                    const std::uint8_t status = session.exchange(m)[kReplyData];
                    ++report.validation_reads;
                    if ((status & 0x80) == 0) {
                        const auto messages = validation_messages(status);
                        if ((status & 0x03) != 0) {
                            throw std::runtime_error(
                                fmt::format("the LightCrafter refused the sequence: {}", fmt::join(messages, "; ")));
                        }
                        report.warnings = messages;
                        break;
                    }
                    if (waited >= timing.validation_limit) {
                        throw std::runtime_error(
                            fmt::format("the LightCrafter did not finish validating in {} ms", waited.count()));
                    }
                    link.wait(timing.validation_poll);
                    waited += timing.validation_poll;
                }
                break;
            }
        }
    }
    return report;
}

std::unique_ptr<Link> open_usb_link() {
    if (hid_init() != 0) throw std::runtime_error("hidapi could not start");
    hid_device* device = hid_open(kUsbVendorId, kUsbProductId, nullptr);
    if (device == nullptr) {
        hid_exit();
        throw std::runtime_error(
            fmt::format("no LightCrafter 4500 found on USB (vendor {:04x}, product {:04x}): connect and power it, and "
                        "let this user open /dev/hidraw* (a udev rule); --dry-run prints the bytes instead",
                        kUsbVendorId, kUsbProductId));
    }
    return std::make_unique<UsbLink>(device);
}

bool device_connected() {
    if (hid_init() != 0) return false;
    hid_device_info* found = hid_enumerate(kUsbVendorId, kUsbProductId);
    const bool any = found != nullptr;
    hid_free_enumeration(found);
    hid_exit();
    return any;
}

std::vector<HidMessage> status_queries() {
    std::vector<HidMessage> q;
    const auto read = [&q](std::string what, std::uint16_t command) {
        q.push_back(make_message(std::move(what), command, {}, true, 0));
    };
    read("versions: application, API, software and sequence configuration", kVersion);
    read("firmware tag", kFirmwareTag);
    read("images in flash", kImagesInFlash);
    read("display mode", kDisplayMode);
    read("sequence state", kSequenceStartStop);
    read("validation status", kValidate);
    read("hardware status", kHardwareStatus);
    read("main status", kMainStatus);
    read("LED current", kLedCurrent);
    return q;
}

DeviceStatus read_status(Link& link, const Timing& timing) {
    Session session(link, timing);
    const auto q = status_queries();
    std::vector<Report> r;
    for (const HidMessage& m : q) r.push_back(session.exchange(m));
    const auto version = [&](std::size_t word) {
        const std::uint8_t* d = &r[0][kReplyData + 4 * word];
        const unsigned patch = d[0] | (d[1] << 8);
        return fmt::format("{}.{}.{}", d[3], d[2], patch);
    };
    DeviceStatus s;
    s.application_version = version(0);
    s.api_version = version(1);
    s.software_config_version = version(2);
    s.sequence_config_version = version(3);
    const auto* tag = reinterpret_cast<const char*>(&r[1][kReplyData]);
    s.firmware_tag.assign(tag, strnlen(tag, 32));
    s.flash_images = r[2][kReplyData];
    s.pattern_mode = r[3][kReplyData] != 0;
    s.sequence_state = r[4][kReplyData];
    s.validation = r[5][kReplyData];
    s.hardware = r[6][kReplyData];
    s.main = r[7][kReplyData];
    for (std::size_t c = 0; c < 3; ++c) s.led_current[c] = 255 - r[8][kReplyData + c];
    return s;
}

std::vector<std::pair<std::string, std::string>> describe(const DeviceStatus& s) {
    const auto bits = [](std::uint8_t value, const std::vector<std::pair<int, const char*>>& names) {
        std::vector<std::string> set;
        for (const auto& [bit, name] : names) {
            if ((value >> bit) & 1u) set.emplace_back(name);
        }
        return fmt::format("0x{:02x}{}{}", value, set.empty() ? "" : ": ", fmt::join(set, ", "));
    };
    const auto validation = validation_messages(s.validation);
    static constexpr std::array<const char*, 3> kStates{"stopped", "paused", "running"};
    return {
        {"firmware",
         fmt::format("application {}, API {}, software config {}, sequence config {}", s.application_version,
                     s.api_version, s.software_config_version, s.sequence_config_version)},
        {"tag", s.firmware_tag.empty() ? "(none)" : s.firmware_tag},
        {"flash", fmt::format("{} images", s.flash_images)},
        {"mode", s.pattern_mode ? "pattern sequence" : "video"},
        {"sequence", s.sequence_state < 3 ? kStates[static_cast<std::size_t>(s.sequence_state)] : "unknown"},
        {"validation",
         fmt::format("0x{:02x}{}{}", s.validation, validation.empty() ? ": valid" : ": ", fmt::join(validation, "; "))},
        {"hardware", bits(s.hardware, {{0, "initialised"},
                                       {2, "DMD reset controller error"},
                                       {3, "forced swap"},
                                       {6, "sequence abort"},
                                       {7, "sequence error"}})},
        {"main", bits(s.main, {{0, "DMD parked"}, {1, "sequence running"}, {2, "buffer frozen"}})},
        {"LED current", fmt::format("red {}, green {}, blue {} (TI's GUI's scale, 0-255)", s.led_current[0],
                                    s.led_current[1], s.led_current[2])},
    };
}

}  // namespace ergbd::pattern::lcr4500
