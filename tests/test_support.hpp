#pragma once
// Helpers shared by the tests: the real recordings, scratch files, raw bytes.

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "ergbd/reconstruct/candidates.hpp"
#include "ergbd/rig/rig.hpp"

namespace ergbd::test {

inline std::filesystem::path real_data(const std::string& name) {
    return std::filesystem::path(ERGBD_REAL_DATA_DIR) / name;
}

/// The default rig with a camera of 1/n the resolution (same field of view): cheaper for tests of whole runs.
inline rig::Rig small_rig(int n) {
    rig::Rig rig = rig::default_rig();
    rig.camera.width /= n;
    rig.camera.height /= n;
    rig.camera.fx /= n;
    rig.camera.fy /= n;
    rig.camera.cx = (rig.camera.width - 1) / 2.0;
    rig.camera.cy = (rig.camera.height - 1) / 2.0;
    return rig;
}

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline void write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

inline std::vector<std::uint8_t> bytes_of(const std::string& text) {
    return {text.begin(), text.end()};
}

template <class Word>
void append(std::vector<std::uint8_t>& bytes, Word w) {
    for (std::size_t i = 0; i < sizeof w; ++i) bytes.push_back(static_cast<std::uint8_t>(w >> (8 * i)));
}

/// What a real rig gives in place of the simulator's true rig: one calibrated by `ergbd calibrate` on a simulated
/// calibration set, made once by the ctest fixture `calibrated_rig` (tests/make_calibrated_rig.sh).
inline const rig::Rig& calibrated_rig() {
    static const rig::Rig rig = [] {
        const std::filesystem::path path = ERGBD_CALIBRATED_RIG;
        if (!std::filesystem::exists(path)) {
            throw std::runtime_error(path.string() + " is missing: `ctest -R calibrated_rig` makes it");
        }
        return rig::load_rig(path);
    }();
    return rig;
}

/// What the projector may hold when nobody says: every sequence the project names, told apart by their triggers.
inline const std::vector<pattern::Sequence>& every_sequence() {
    static const std::vector<pattern::Sequence> all = reconstruct::project_sequences();
    return all;
}

/// A fresh directory per test, removed afterwards.
class ScratchDir : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string("ergbd_test_") + info->test_suite_name() + "_" + info->name();
        std::replace(name.begin(), name.end(), '/', '_');  // parameterised tests have slashes in their names
        dir_ = std::filesystem::temp_directory_path() / name;
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }
    [[nodiscard]] std::filesystem::path path(const std::string& name) const { return dir_ / name; }

    std::filesystem::path dir_;
};

}  // namespace ergbd::test
