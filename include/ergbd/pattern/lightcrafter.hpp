#pragma once
// Exporting a sequence to the TI DLP LightCrafter 4500 (DLPC350 controller): 1-bit patterns packed into 24-bit
// flash images, the pattern LUT, and the USB HID command stream that configures and starts the sequence.
//
// Facts from TI's own DLPC350 API sources (as shipped in open tools such as slstudio) and its LightCrafter 4500
// GUI; see docs/sequences.md. Sequences whose patterns all share one exposure and period use the standard
// pattern mode (128 LUT entries, 64 images); any other, such as every sequence with an ID pattern, uses the
// variable-exposure mode (1824 entries, 256 images), where each entry carries its own exposure and period.

#include <array>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "ergbd/pattern/sequence.hpp"

namespace ergbd::pattern::lcr4500 {

inline constexpr std::uint16_t kUsbVendorId = 0x0451;
inline constexpr std::uint16_t kUsbProductId = 0x6401;
inline constexpr int kReportBytes = 64;  // hidapi writes a report id 0 before each

/// One pattern LUT entry (bits as the DLPC350 takes them; sent least significant byte first).
struct LutEntry {
    int trigger_type = 3;        ///< bits 0-1: 0 internal, 1 external rising, 2 external falling, 3 continue
    int pattern_number = 0;      ///< bits 2-7: 0-7 G0-G7, 8-15 R0-R7, 16-23 B0-B7 of the flash image
    int bit_depth = 1;           ///< bits 8-11
    Led led = Led::White;        ///< bits 12-14
    bool invert = false;         ///< bit 16
    bool insert_black = false;   ///< bit 17 (needs at least 230 us of dark time)
    bool buffer_swap = false;    ///< bit 18: set whenever the flash image changes
    bool trig_out_prev = false;  ///< bit 19
    int exposure_us = 0;         ///< variable-exposure mode: this entry's exposure
    int period_us = 0;           ///< and its period
    int image = 0;               ///< which packed image (index into Program::images)

    [[nodiscard]] std::uint32_t word() const;
};

struct Program {
    bool variable_exposure = false;
    std::vector<LutEntry> lut;      ///< one per pattern, in order
    std::vector<int> image_lut;     ///< the flash images in order of use (one per buffer swap)
    std::vector<cv::Mat3b> images;  ///< 24-bit images, 1140 rows x 912 columns, BGR as written to BMP
    int exposure_us = 0;            ///< standard mode: every pattern's
    int period_us = 0;
    int patterns_per_trig_out2 = 0;                 ///< TRIG_OUT_2 pulses once per scan
    std::optional<std::array<int, 3>> led_current;  ///< R, G, B as TI's GUI shows them (0-255); unset: left as is
};

/// Packs 1-bit planes (255 or 0 per mirror, 1140 x 912) into 24-bit images, 24 planes to an image: plane k goes to
/// image k / 24 as pattern number k % 24 (G0-G7 in the green byte, R0-R7 red, B0-B7 blue).
std::vector<cv::Mat3b> pack_bit_planes(const std::vector<cv::Mat1b>& planes);
/// The plane of `pattern_number` (0-23) in a packed image, 255 where set.
cv::Mat1b unpack_bit_plane(const cv::Mat3b& image, int pattern_number);

/// The program for a sequence: planes rendered and de-duplicated (mode 4's three colours share them), packed, and
/// the LUT. Throws SequenceError if it exceeds the DLPC350's entries or images for its mode.
Program make_program(const Sequence& seq);

using Report = std::array<std::uint8_t, kReportBytes>;

/// What a message waits for, beyond a write's ACK. The read-backs follow TI's LightCrafter 4500 GUI.
enum class Expect {
    Ack,          ///< a write, acknowledged
    Reply,        ///< a read: its data
    Stopped,      ///< read the sequence state (0x1A24) until it is 0, re-sending the write before it if not
    PatternMode,  ///< read the display mode (0x1A1B) until it is 1, re-sending the write before it if not
    Validated,    ///< read the validation status (0x1A1A) until bit 7 clears: bits 0-1 fail, bits 2-4 are warnings
};

/// Several sequences in one flash, as the adaptive policy's set needs them: every distinct plane stored once (by its
/// mirrors: the blank, the solid and lines in the same columns are shared), packed so that each sequence's planes lie
/// in as few images as they need and at most the two the DLPC350 preloads when it has 48 planes or fewer; a sequence
/// whose shared planes would spread it wider gets copies in images of its own.
struct FlashSet {
    std::vector<cv::Mat3b> images;  ///< the flash, in index order
    std::vector<Program> programs;  ///< per sequence, in the order given: its LUTs into `images` (no images of its own)
};
FlashSet make_flash_set(const std::vector<Sequence>& sequences);

/// One USB HID message to the DLPC350: a write (answered by an ACK) or a read.
struct HidMessage {
    std::string what;  ///< for people: "pattern display mode = 1"
    std::uint16_t command = 0;
    std::vector<std::uint8_t> data;
    bool read = false;
    Expect expect = Expect::Ack;
    /// The 64-byte reports: [flags, sequence, length lo, length hi, command lo, command hi, data...], then the rest
    /// of the data in further reports, zero-padded.
    std::vector<Report> reports;
};

/// Encodes one message. `sequence` is the message's sequence byte.
HidMessage make_message(std::string what, std::uint16_t command, std::vector<std::uint8_t> data, bool read,
                        std::uint8_t sequence, Expect expect = Expect::Ack);

/// 0x0B01's bytes for currents in the GUI's convention: the LightCrafter 4500's LED drivers take 255 - value.
std::vector<std::uint8_t> led_current_bytes(const std::array<int, 3>& current);

/// The messages that stop the projector (and check it stopped), set pattern mode (and check it), configure the
/// program (TRIG_OUT_1 high during each exposure, LEDs under the sequencer, their currents if set), validate it
/// and start it, in TI's GUI's order.
std::vector<HidMessage> command_stream(const Program& program);

/// The messages that switch the running projector to another program of its flash (FlashSet): stop (read back),
/// the program's LED currents if it sets them, its configuration and LUTs, validate (polled) and start. What
/// command_stream() set besides (pattern mode from flash, TRIG_OUT_1, the LEDs under the sequencer) stays as it was.
std::vector<HidMessage> switch_stream(const Program& program);

/// What a switch costs in time, the projector dark from the stop until the new program's first pattern. TI documents
/// none of it (docs/adaptive.md): these are the figures TI's own tools wait, and assumptions, one place to change.
struct SwitchTiming {
    /// A 64-byte report each way: one a millisecond, a USB full-speed HID interrupt endpoint's interval (assumed:
    /// TI's tools read an answer after every write; check with `lsusb -v -d 0451:6401`).
    std::chrono::microseconds report{1000};
    /// From the stop to reading back that it took: TI's DLP SDK waits 10 ms (its GUI 100 ms).
    std::chrono::microseconds stop{10000};
    /// Validation: TI's SDK waits 100 ms before its first poll (no figure published).
    std::chrono::microseconds validation{100000};
    /// An image the new program uses that the old one did not, loaded into the controller's buffer: the
    /// LightCrafter 4500 User's Guide's worst case for a 24-bit image.
    std::chrono::microseconds image_load{200000};
};
struct SwitchCost {
    int reports = 0;        ///< 64-byte reports out and answers back
    int images_loaded = 0;  ///< flash images of the new program not in the old one's
    std::chrono::microseconds usb{0}, stop{0}, validation{0}, images{0};
    [[nodiscard]] std::chrono::microseconds total() const { return usb + stop + validation + images; }
};
/// The cost of `stream` (switch_stream(to)) when `from` was running.
SwitchCost switch_cost(const std::vector<HidMessage>& stream, const Program& from, const Program& to,
                       const SwitchTiming& timing = {});
/// The cost of switching a flash set's program `from` to its program `to` (indices into FlashSet::programs).
SwitchCost switch_cost(const FlashSet& flash, int from, int to, const SwitchTiming& timing = {});
/// The cost of changing only the LED currents of the sequence running: one write (0x0B01) and its answer, with no
/// stop (the DLPC350 takes it while the sequence runs).
SwitchCost led_current_cost(const SwitchTiming& timing = {});

/// The link to the DLPC350: 64-byte reports out, its answers back. hidapi's for the device; tests give a simulated one.
class Link {
public:
    virtual ~Link() = default;
    virtual void send(const Report& report) = 0;
    /// The next report from the device, or nothing within `timeout`.
    virtual std::optional<Report> receive(std::chrono::milliseconds timeout) = 0;
    /// Gives the device time (to stop, to change mode, to validate). A simulated device's link counts it.
    virtual void wait(std::chrono::milliseconds time) = 0;
};

/// The LightCrafter 4500 on USB. Throws std::runtime_error saying what to do when none is found.
std::unique_ptr<Link> open_usb_link();
/// Whether a LightCrafter 4500 is on USB.
bool device_connected();

/// How long to wait for the device: TI's GUI waits 100 ms after a stop or a mode change and checks up to 7 times,
/// and polls the validation once a second for up to about 7 s.
struct Timing {
    std::chrono::milliseconds settle{100};
    int attempts = 7;
    std::chrono::milliseconds validation_poll{100};
    std::chrono::milliseconds validation_limit{7000};
    std::chrono::milliseconds reply_timeout{2000};
};

/// What the device said while it took the stream.
struct UploadReport {
    std::vector<std::string> warnings;  ///< the validation's warnings (bits 2-4), as TI's tools word them
    int stop_sends = 0;                 ///< how many times the stop had to be sent
    int validation_reads = 0;
};

/// Sends the stream, checking each ACK, the read-backs and the validation. Throws std::runtime_error naming the
/// message the device refused, or what did not take effect.
UploadReport upload(Link& link, const std::vector<HidMessage>& stream, const Timing& timing = {});

/// The validation status's bits 0-4 as TI's tools word them (bits 0-1 errors, 2-4 warnings).
std::vector<std::string> validation_messages(std::uint8_t status);

/// What `ergbd projector status` reads: versions, the flash, the state, the LEDs.
struct DeviceStatus {
    std::string application_version, api_version, software_config_version, sequence_config_version;  ///< x.y.z
    std::string firmware_tag;
    int flash_images = 0;
    bool pattern_mode = false;
    int sequence_state = 0;  ///< 0 stopped, 1 paused, 2 running
    std::uint8_t validation = 0, hardware = 0, main = 0;
    std::array<int, 3> led_current{};  ///< in TI's GUI's convention
};
/// The reads status() sends, in order (for --dry-run).
std::vector<HidMessage> status_queries();
DeviceStatus read_status(Link& link, const Timing& timing = {});
/// The status for people: one "name  value" line each, the status bytes' set bits named.
std::vector<std::pair<std::string, std::string>> describe(const DeviceStatus& status);

}  // namespace ergbd::pattern::lcr4500
