#include "ergbd/pattern/session.hpp"

#include <chrono>

#include <fmt/chrono.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "yaml_file.hpp"

#include "ergbd/io/text_file.hpp"

namespace ergbd::pattern {

namespace {

std::filesystem::path resolve(const Session& session, const std::string& file) {
    const std::filesystem::path p(file);
    return p.is_absolute() || session.folder.empty() ? p : session.folder / p;
}

// A name as a name; a file relative to the session's folder.
SequenceSpec spec_of(const Session& session, const std::string& entry) {
    try {
        return parse_sequence_name(entry);
    } catch (const SequenceError&) {
        return load_sequence_file(resolve(session, entry));
    }
}

}  // namespace

Session session_as_named(const std::filesystem::path& session_path, const std::vector<std::string>& sequences,
                         const std::string& rig, std::string writer) {
    const auto folder = std::filesystem::absolute(session_path).parent_path();
    const auto seen_from_session = [&](const std::string& file) {
        return std::filesystem::relative(std::filesystem::absolute(file), folder).string();
    };
    Session session;
    for (const std::string& s : sequences) {
        const bool is_name = make_sequence(sequence_spec_from_argument(s)).name == s;
        session.sequences.push_back(is_name ? s : seen_from_session(s));
    }
    session.rig = rig.empty() ? std::string() : seen_from_session(rig);
    session.writer = std::move(writer);
    return session;
}

void write_session(const std::filesystem::path& path, const Session& session) {
    Session s = session;
    s.folder = path.parent_path();
    YAML::Emitter out;
    out << YAML::Comment("ergbd session: what the projector ran. 'ergbd reconstruct' reads it beside a recording.");
    out << YAML::BeginMap;
    const std::string created =
        s.created.empty() ? fmt::format("{:%Y-%m-%dT%H:%M:%SZ}",
                                        std::chrono::floor<std::chrono::seconds>(std::chrono::system_clock::now()))
                          : s.created;
    out << YAML::Key << "created" << YAML::Value << created;
    if (!s.writer.empty()) out << YAML::Key << "writer" << YAML::Value << s.writer;
    if (!s.rig.empty()) out << YAML::Key << "rig" << YAML::Value << s.rig;
    out << YAML::Key << "sequences" << YAML::Value << YAML::BeginSeq;
    for (const std::string& entry : s.sequences) {
        const Sequence seq = make_sequence(spec_of(s, entry));
        out << YAML::BeginMap << YAML::Key << "name" << YAML::Value << entry;
        out << YAML::Key << "id_exposure_us" << YAML::Value << seq.id_exposure_us();
        out << YAML::Key << "code_exposure_us" << YAML::Value << seq.code_exposure_us();
        out << YAML::Key << "duration_us" << YAML::Value << seq.duration_us << YAML::EndMap;
    }
    out << YAML::EndSeq << YAML::EndMap;
    write_text_file(path, std::string(out.c_str()) + "\n");
}

Session load_session(const std::filesystem::path& path) {
    const std::string file = path.string();
    const YAML::Node root = detail::load_yaml(path, "session file");
    Session s;
    s.folder = path.parent_path();
    try {
        if (!root.IsMap() || !root["sequences"] || !root["sequences"].IsSequence() || root["sequences"].size() == 0) {
            throw SequenceError(fmt::format("{}: expected a map with 'sequences', a list of at least one", file));
        }
        if (root["rig"]) s.rig = root["rig"].as<std::string>();
        if (root["created"]) s.created = root["created"].as<std::string>();
        if (root["writer"]) s.writer = root["writer"].as<std::string>();
        for (const auto& entry : root["sequences"]) {
            if (!entry.IsMap() || !entry["name"]) {
                throw SequenceError(
                    fmt::format("{}: line {}: expected a sequence entry with 'name'", file, entry.Mark().line + 1));
            }
            const std::string name = entry["name"].as<std::string>();
            const Sequence seq = make_sequence(spec_of(s, name));
            for (const auto& [key, value] : {std::pair{"id_exposure_us", seq.id_exposure_us()},
                                             std::pair{"code_exposure_us", seq.code_exposure_us()}}) {
                if (entry[key] && entry[key].as<int>() != value) {
                    throw SequenceError(fmt::format(
                        "{}: line {}: sequence '{}': {} is {} in the session but {} as the sequence is now: the "
                        "recording's triggers were made by another sequence than '{}' describes",
                        file, entry.Mark().line + 1, name, key, entry[key].as<int>(), value, name));
                }
            }
            s.sequences.push_back(name);
        }
    } catch (const YAML::Exception& e) {
        throw SequenceError(fmt::format("{}: line {}: {}", file, e.mark.line + 1, e.msg));
    }
    return s;
}

std::vector<Sequence> session_sequences(const Session& session) {
    std::vector<Sequence> out;
    for (const std::string& entry : session.sequences) out.push_back(make_sequence(spec_of(session, entry)));
    return out;
}

std::filesystem::path session_rig(const Session& session) {
    return session.rig.empty() ? std::filesystem::path() : resolve(session, session.rig);
}

}  // namespace ergbd::pattern
