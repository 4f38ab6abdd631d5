#pragma once
// A recording in, a folder of results out: what `ergbd reconstruct` does, as one call.
//
//     auto run = ergbd::reconstruct::reconstruct_to_directory("sim/recording.raw",
//     ergbd::rig::load_rig("sim/rig.yaml"),
//                                                            {ergbd::pattern::make_sequence(...)}, {}, "out", {});
//
// Writes the last complete frame's files (frames/frame_files.hpp), every frame into frames/ if asked, the tagged
// events if asked, and summary.json.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ergbd/reconstruct/reconstructor.hpp"

namespace ergbd::reconstruct {

/// The run's report beside the frame's files.
inline constexpr std::string_view kSummaryFile = "summary.json";
/// The folder every frame goes into with OutputOptions::every_frame, each file named scan_NNNNN_<name>.
inline constexpr std::string_view kEveryFrameFolder = "frames";

/// What reconstruct_to_directory() writes, for a help text: the frame's files with what each holds, the summary,
/// and the folder of every frame.
std::string output_files_help();

struct OutputOptions {
    bool every_frame = false;                     ///< also frames/scan_NNNNN_*.png and .ply for every frame
    std::optional<std::filesystem::path> events;  ///< tagged events (.csv: CSV, else binary)
    std::function<void(double)> progress;         ///< share of the file read, now and then
};

struct ReconstructionRun {
    std::uint64_t events = 0;  ///< CD events read
    std::uint64_t triggers = 0;
    tag::OutcomeCounts outcomes{};
    trigger::SequencerCounts sequencer;
    std::vector<std::uint64_t> scans_per_sequence;
    tag::LatencyEstimate latency;
    frames::FrameStats frames;
    std::size_t peak_pending = 0;
    double seconds = 0;         ///< all of it
    double setup_seconds = 0;   ///< opening the recording and building the tables (each sequence's when first seen)
    double write_seconds = 0;   ///< writing frames, events and summary files
    double decode_seconds = 0;  ///< reading and decoding the file
    /// The events' share: decoding, tagging and making frames (neither setup nor writing).
    [[nodiscard]] double event_seconds() const { return seconds - setup_seconds - write_seconds; }
    timestamp_us first_t = 0, last_t = 0;
    std::optional<frames::Frame> frame;  ///< the one written at the top of the folder
    std::vector<std::filesystem::path> files;
};

ReconstructionRun reconstruct_to_directory(const std::filesystem::path& recording, const rig::Rig& rig,
                                           std::vector<pattern::Sequence> candidates, const ReconstructOptions& options,
                                           const std::filesystem::path& dir, const OutputOptions& output);

/// Every sequence the project names, which their triggers tell apart: M1, and the paper's M2L1, M3L23, M3L45,
/// M3D45 and M4L23 with their -wide, -dense and -gap variants (M1 and M1-gap too).
std::vector<std::string> project_sequence_names();
/// Those sequences, made.
std::vector<pattern::Sequence> project_sequences();

/// The sequences to try when the user names none: those of the session file beside the recording
/// (pattern/session.hpp), else project_sequence_names(), told apart by their trigger pulses.
std::vector<pattern::Sequence> default_candidates(const std::filesystem::path& recording, std::string* source);

/// The rig to use when the user names none: the session file's beside the recording, else rig.yaml beside it;
/// empty if neither. `source`, if given, says which.
std::filesystem::path default_rig(const std::filesystem::path& recording, std::string* source = nullptr);

}  // namespace ergbd::reconstruct
