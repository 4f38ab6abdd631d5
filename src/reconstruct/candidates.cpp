#include "ergbd/reconstruct/candidates.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "ergbd/pattern/session.hpp"

namespace ergbd::reconstruct {

std::vector<std::string> project_sequence_names() {
    // Colour in masks: the sequence the demo runs (docs/sequences.md, "Colour masks").
    std::vector<std::string> names{"M1", "M1-gap", "M3L31-masks16-gap"};
    for (const char* base : {"M2L1", "M3L23", "M3L45", "M3D45", "M4L23"}) {
        for (const char* spread : {"", "-wide", "-dense"}) {
            for (const char* gap : {"", "-gap"}) names.push_back(fmt::format("{}{}{}", base, spread, gap));
        }
    }
    return names;
}

std::vector<pattern::Sequence> project_sequences() {
    std::vector<pattern::Sequence> out;
    for (const std::string& name : project_sequence_names()) {
        out.push_back(pattern::make_sequence(pattern::parse_sequence_name(name)));
    }
    return out;
}

std::vector<pattern::Sequence> default_candidates(const std::filesystem::path& recording, std::string* source) {
    const auto session = recording.parent_path() / pattern::kSessionFile;
    if (std::filesystem::exists(session)) {
        const auto s = pattern::load_session(session);
        if (source) *source = fmt::format("{} (from {})", fmt::join(s.sequences, ", "), session.string());
        return pattern::session_sequences(s);
    }
    if (source) *source = "found from the trigger pulses among the project's named sequences (no session file)";
    return project_sequences();
}

std::filesystem::path default_rig(const std::filesystem::path& recording, std::string* source) {
    const auto session = recording.parent_path() / pattern::kSessionFile;
    if (std::filesystem::exists(session)) {
        const auto rig = pattern::session_rig(pattern::load_session(session));
        if (source) *source = "the session file's";
        if (!rig.empty()) return rig;
    }
    const auto beside = recording.parent_path() / "rig.yaml";
    if (source) *source = "the rig.yaml beside the recording";
    return std::filesystem::exists(beside) ? beside : std::filesystem::path();
}

}  // namespace ergbd::reconstruct
