// The docs against what they describe: the layers the build enforces, and the files a reconstruction writes.

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "ergbd/frames/frame_files.hpp"
#include "ergbd/live/folder_sink.hpp"

namespace ergbd {
namespace {

std::string read_source(const std::string& path) {
    std::ifstream in(std::filesystem::path(ERGBD_SOURCE_DIR) / path);
    std::stringstream text;
    text << in.rdbuf();
    return text.str();
}

using Layers = std::map<std::string, std::set<std::string>>;

std::set<std::string> words(const std::string& text, const std::regex& separator) {
    std::set<std::string> out;
    for (std::sregex_token_iterator it(text.begin(), text.end(), separator, -1), end; it != end; ++it) {
        if (!it->str().empty()) out.insert(it->str());
    }
    return out;
}

TEST(Docs, TheArchitecturePagesLayersAreTheOnesTheBuildEnforces) {
    // src/CMakeLists.txt: ergbd_stage(NAME [STAGES a b ...] [PUBLIC ...] [PRIVATE ...])
    Layers built;
    const std::string cmake = read_source("src/CMakeLists.txt");
    const std::regex stage(R"(\n *ergbd_stage\((\w+)( STAGES ([\w ]+?))?( PUBLIC| PRIVATE|\)))");
    for (std::sregex_iterator it(cmake.begin(), cmake.end(), stage), end; it != end; ++it) {
        built[(*it)[1]] = words((*it)[3], std::regex(" "));
    }
    // docs/architecture.md: | stage | builds on | what it holds |
    Layers documented;
    const std::string page = read_source("docs/architecture.md");
    const std::regex row(R"(\n\| (\w+) \|([\w, ]*)\| [^\n]*)");
    const auto table = page.substr(page.find("| stage | builds on |"));
    for (std::sregex_iterator it(table.begin(), table.end(), row), end; it != end; ++it) {
        if ((*it)[1] == "pass") break;  // the next table
        documented[(*it)[1]] = words((*it)[2], std::regex("[, ]+"));
    }
    EXPECT_GE(built.size(), 15u);
    EXPECT_EQ(documented, built);
}

TEST(Docs, TheReconstructionPageNamesEveryFileAFrameWrites) {
    const std::string page = read_source("docs/reconstruction.md");
    for (const frames::FrameFile& f : frames::kFrameFiles) {
        EXPECT_NE(page.find(fmt::format("`{}`", f.name)), std::string::npos) << f.name;
    }
    EXPECT_NE(page.find(fmt::format("`{}`", live::kSummaryFile)), std::string::npos);
}

}  // namespace
}  // namespace ergbd
