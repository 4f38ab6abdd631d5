#pragma once
// A finished run's folder (what `ergbd reconstruct` and `ergbd run` write) as frames to step through: every frame
// of frames/ when it was written with --every-frame, else the one frame at the top.

#include <filesystem>
#include <string>
#include <vector>

#include "ergbd/frames/frame.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::view {

class FolderFrames {
public:
    /// Throws FileError naming the folder if it holds no frame.
    FolderFrames(std::filesystem::path dir, const rig::Rig& rig);
    [[nodiscard]] std::size_t size() const { return stems_.size(); }
    /// "scan 412" for frames/scan_00412_*, "the run's frame" for the top one.
    [[nodiscard]] std::string name(std::size_t i) const;
    /// Read from its files (frames::read_frame); first_scan and last_scan from its name.
    [[nodiscard]] frames::Frame frame(std::size_t i) const;

private:
    std::filesystem::path dir_;
    rig::Intrinsics camera_;
    std::vector<std::filesystem::path> stems_;  // relative to dir_: "frames/scan_00412_" or ""
};

}  // namespace ergbd::view
