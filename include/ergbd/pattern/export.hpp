#pragma once
// Everything about a sequence a user or a projector needs, written to a folder: what `ergbd patterns` does.
//
//   DIR/native/NNN_LABEL.png      the DMD's 912 x 1140 images, one per pattern
//   DIR/preview/NNN_LABEL.png     the same in orthogonal geometry (1824 x 1140), as the surface sees them
//   DIR/contact_sheet.png         every pattern in order, tinted with its LED colour
//   DIR/sequence.json             patterns, lines or dots, coverage, timing, the trigger edges of one scan
//   DIR/lightcrafter/image_NN.bmp 24-bit flash images with the patterns packed as bit planes
//   DIR/lightcrafter/lut.json     the pattern LUT, image LUT and mode
//   DIR/lightcrafter/commands.txt the USB HID command stream, message by message, in hex
//   DIR/lightcrafter/commands.bin the same reports, 64 bytes each

#include <filesystem>
#include <vector>

#include "ergbd/pattern/lightcrafter.hpp"
#include "ergbd/pattern/sequence.hpp"

namespace ergbd::pattern {

struct ExportedFiles {
    std::filesystem::path contact_sheet;
    std::filesystem::path sequence_json;
    std::vector<std::filesystem::path> native;
    std::vector<std::filesystem::path> previews;
    std::vector<std::filesystem::path> flash_images;
    std::filesystem::path lut_json;
    std::filesystem::path commands_txt;
    std::filesystem::path commands_bin;
};

/// Writes the folder (created if needed). Throws FileError if a file cannot be written.
ExportedFiles export_sequence(const Sequence& seq, const lcr4500::Program& program, const std::filesystem::path& dir);

/// A flash set's images (lcr4500::make_flash_set) as DIR/image_NN.bmp, in index order. Returns the paths.
std::vector<std::filesystem::path> write_flash_images(const std::vector<cv::Mat3b>& images,
                                                      const std::filesystem::path& dir);
/// The sequence as JSON (what sequence.json holds).
std::string sequence_json(const Sequence& seq);

}  // namespace ergbd::pattern
