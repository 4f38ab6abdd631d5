#pragma once
// Exporting a sequence to the TI DLP LightCrafter 4500 (DLPC350 controller): 1-bit patterns packed into 24-bit
// flash images, the pattern LUT, and the USB HID command stream that configures and starts the sequence.
//
// Facts from TI's own DLPC350 API sources (as shipped in open tools such as slstudio) and its LightCrafter 4500
// GUI; see docs/sequences.md. Sequences whose patterns all share one exposure and period use the standard
// pattern mode (128 LUT entries, 64 images); any other, such as every sequence with an ID pattern, uses the
// variable-exposure mode (1824 entries, 256 images), where each entry carries its own exposure and period.

#include <array>
#include <cstdint>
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
    int patterns_per_trig_out2 = 0;  ///< TRIG_OUT_2 pulses once per scan
};

/// Packs 1-bit planes (255 or 0 per mirror, 1140 x 912) into 24-bit images, 24 planes to an image: plane k goes to
/// image k / 24 as pattern number k % 24 (G0-G7 in the green byte, R0-R7 red, B0-B7 blue).
std::vector<cv::Mat3b> pack_bit_planes(const std::vector<cv::Mat1b>& planes);
/// The plane of `pattern_number` (0-23) in a packed image, 255 where set.
cv::Mat1b unpack_bit_plane(const cv::Mat3b& image, int pattern_number);

/// The program for a sequence: planes rendered and de-duplicated (mode 4's three colours share them), packed, and
/// the LUT. Throws SequenceError if it exceeds the DLPC350's entries or images for its mode.
Program make_program(const Sequence& seq);

/// One USB HID message to the DLPC350: a write (optionally answered by an ACK) or a read.
struct HidMessage {
    std::string what;  ///< for people: "pattern display mode = 1"
    std::uint16_t command = 0;
    std::vector<std::uint8_t> data;
    bool read = false;
    /// The 64-byte reports: [flags, sequence, length lo, length hi, command lo, command hi, data...], then the rest
    /// of the data in further reports, zero-padded.
    std::vector<std::array<std::uint8_t, kReportBytes>> reports;
};

/// Encodes one message. `sequence` is the message's sequence byte.
HidMessage make_message(std::string what, std::uint16_t command, std::vector<std::uint8_t> data, bool read,
                        std::uint8_t sequence);

/// The messages that stop the projector, configure the program (TRIG_OUT_1 high during each exposure, LEDs under
/// the sequencer), validate it and start it, in TI's GUI's order.
std::vector<HidMessage> command_stream(const Program& program);

/// Whether a LightCrafter 4500 is on USB.
bool device_connected();

/// Sends the stream to a connected LightCrafter 4500 through hidapi, checking each ACK and the validation status.
/// Throws std::runtime_error with a clear message if no device is found, or if it refuses a command.
void upload(const std::vector<HidMessage>& stream);

}  // namespace ergbd::pattern::lcr4500
