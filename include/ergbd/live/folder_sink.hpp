#pragma once
// The sinks that write files: a folder of frames as `ergbd reconstruct` and `ergbd run` write it, and the tagged
// events.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ergbd/frames/persistent_colour.hpp"
#include "ergbd/live/pipeline.hpp"
#include "ergbd/tag/tagged_event_writer.hpp"

namespace ergbd::live {

/// The run's report beside the frame's files.
inline constexpr std::string_view kSummaryFile = "summary.json";
/// The folder every frame goes into with FolderOptions::every_frame, each file named scan_NNNNN_<name>.
inline constexpr std::string_view kEveryFrameFolder = "frames";
/// Every pixel's latest colour over the run (frames::PersistentColour), 8-bit sRGB, black none; and its age at the
/// end of the run, colour-mapped.
inline constexpr std::string_view kColourAgeFile = "colour_age.png";

/// What a FolderSink writes, for a help text: the frame's files with what each holds, the summary, and the folder
/// of every frame.
std::string folder_files_help();

struct FolderOptions {
    bool every_frame = false;  ///< also frames/scan_NNNNN_*.png and .ply for every frame
};

/// The last complete frame's files (frames/frame_files.hpp) at the top of the folder, every pixel's latest colour over
/// the run and its age, every frame into frames/ if asked, and summary.json. Whatever an earlier run wrote there that
/// this one writes is removed first: no stale depth.png beside a new summary.
class FolderSink final : public Sink {
public:
    FolderSink(std::filesystem::path dir, FolderOptions options);
    void take(const Output& output) override;
    void finish(const RunReport& report) override;

    /// After finish(): the frame at the top of the folder, and every file written.
    [[nodiscard]] const std::optional<frames::Frame>& frame() const { return written_; }
    /// Every pixel's latest colour over the frames taken so far.
    [[nodiscard]] const frames::PersistentColour& latest_colour() const { return latest_colour_; }
    [[nodiscard]] const std::vector<std::filesystem::path>& files() const { return files_; }

private:
    void add(const std::vector<std::filesystem::path>& files);
    std::filesystem::path dir_;
    FolderOptions options_;
    std::optional<frames::Frame> last_complete_, last_any_, written_;
    frames::PersistentColour latest_colour_;
    std::vector<std::filesystem::path> files_;
};

/// Every tagged event, as tag::TaggedEventWriter writes them (.csv: CSV, else binary).
class TaggedEventsSink final : public Sink {
public:
    explicit TaggedEventsSink(const std::filesystem::path& path);
    [[nodiscard]] bool wants_tagged() const override { return true; }
    void take(const Output& output) override;
    void finish(const RunReport& report) override;
    [[nodiscard]] std::uint64_t written() const { return writer_.written(); }

private:
    tag::TaggedEventWriter writer_;
};

}  // namespace ergbd::live
