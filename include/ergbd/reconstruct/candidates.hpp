#pragma once
// What a reconstruction of a recording starts from when the user names nothing: the sequences it may hold and the
// rig it was made with, from the session file beside it (pattern/session.hpp), else every sequence the project names.

#include <filesystem>
#include <string>
#include <vector>

#include "ergbd/pattern/sequence.hpp"

namespace ergbd::reconstruct {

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
