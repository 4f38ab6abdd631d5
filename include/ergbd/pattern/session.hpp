#pragma once
// A session: what the projector ran, written where the recordings go and read beside a recording.
//
//     ergbd::pattern::write_session("rec/session.yaml", {.sequences = {"M3L45"}, .rig = "rig.yaml"});
//     const auto session = ergbd::pattern::load_session("rec/session.yaml");
//     const auto sequences = ergbd::pattern::session_sequences(session);  // with their ID codes checked
//
// `ergbd projector upload` and `ergbd simulate` write it; `ergbd reconstruct` reads it beside a recording for the
// sequences (and the rig) when none are named. A recording alone names its sequence by its triggers; the session
// says which sequences to expect, and which rig.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "ergbd/pattern/sequence.hpp"

namespace ergbd::pattern {

inline constexpr std::string_view kSessionFile = "session.yaml";

struct Session {
    std::vector<std::string> sequences;  ///< names or YAML files (relative to the session's folder), as uploaded
    std::string rig;                     ///< the rig file (relative to the session's folder); empty: not said
    std::string created;                 ///< UTC, ISO 8601; empty: now
    std::string writer;                  ///< the command that wrote it
    std::filesystem::path folder;        ///< where it was read from (load_session), for the relative paths
};

/// The session of sequences and a rig as a user names them (names as they are; files, relative to where the
/// session will be written, so that the folder can move).
Session session_as_named(const std::filesystem::path& session_path, const std::vector<std::string>& sequences,
                         const std::string& rig, std::string writer);

/// Writes the session with each sequence's ID and code exposures and scan duration (for people and other tools).
/// Throws FileError if it cannot be written.
void write_session(const std::filesystem::path& path, const Session& session);
/// Reads a session; throws SequenceError naming the file, the entry and what was expected.
Session load_session(const std::filesystem::path& path);
/// The session's sequences, made; throws SequenceError if one's ID or code exposure differs from what the file
/// says (the sequence file changed since the upload).
std::vector<Sequence> session_sequences(const Session& session);
/// The session's rig file, resolved against its folder; empty if it names none.
std::filesystem::path session_rig(const Session& session);

}  // namespace ergbd::pattern
