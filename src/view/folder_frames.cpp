#include "ergbd/view/folder_frames.hpp"

#include <algorithm>

#include <fmt/format.h>

#include "ergbd/frames/frame_files.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/live/folder_sink.hpp"

namespace ergbd::view {
namespace {

constexpr std::string_view kDepthFile = "depth.tiff";  // the float depth: what a frame is read from

// "scan_00412_" -> 412.
std::int64_t scan_of(const std::string& stem) {
    return std::stoll(stem.substr(5, stem.size() - 6));
}

}  // namespace

FolderFrames::FolderFrames(std::filesystem::path dir, const rig::Rig& rig) : dir_(std::move(dir)), camera_(rig.camera) {
    std::error_code ec;
    const auto every = dir_ / live::kEveryFrameFolder;
    if (std::filesystem::is_directory(every, ec)) {
        for (const auto& entry : std::filesystem::directory_iterator(every, ec)) {
            const std::string name = entry.path().filename().string();
            if (!name.ends_with(kDepthFile)) continue;
            const std::string stem = name.substr(0, name.size() - kDepthFile.size());  // "scan_00412_"
            const bool scan =
                stem.size() > 6 && stem.starts_with("scan_") && stem.ends_with('_') &&
                std::all_of(stem.begin() + 5, stem.end() - 1, [](char c) { return c >= '0' && c <= '9'; });
            if (scan) stems_.push_back(std::filesystem::path(live::kEveryFrameFolder) / stem);
        }
        std::sort(stems_.begin(), stems_.end());
    }
    if (stems_.empty() && std::filesystem::is_regular_file(dir_ / kDepthFile, ec)) stems_.emplace_back();
    if (stems_.empty()) {
        throw FileError(
            fmt::format("{}: no frame here (expected {} or {}/scan_NNNNN_{}, as `ergbd reconstruct` "
                        "writes them)",
                        dir_.string(), kDepthFile, live::kEveryFrameFolder, kDepthFile));
    }
}

std::string FolderFrames::name(std::size_t i) const {
    const std::string stem = stems_.at(i).filename().string();
    return stem.empty() ? "the run's frame" : fmt::format("scan {}", scan_of(stem));
}

frames::Frame FolderFrames::frame(std::size_t i) const {
    const std::filesystem::path stem = stems_.at(i);
    frames::Frame f = frames::read_frame(dir_ / stem.parent_path(), stem.filename().string(), camera_);
    if (!stem.empty()) f.first_scan = f.last_scan = scan_of(stem.filename().string());
    return f;
}

}  // namespace ergbd::view
