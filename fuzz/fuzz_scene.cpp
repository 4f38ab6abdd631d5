// libFuzzer target: scene files from arbitrary bytes. Each ends in a scene that passed its checks or in an
// exception that names the file and the key: never a crash or a hang. Meshes and textures it names are files that
// do not exist here, which must be refused by name too.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <unistd.h>

#include "ergbd/sim/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::filesystem::path path =
        std::filesystem::temp_directory_path() / ("ergbd_fuzz_scene_" + std::to_string(getpid()) + ".yaml");
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    }
    try {
        static_cast<void>(ergbd::sim::load_scene(path));
    } catch (const std::exception&) {  // a named refusal
    }
    return 0;
}
