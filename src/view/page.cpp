#include "ergbd/view/page.hpp"

#include <cstdlib>
#include <filesystem>

namespace ergbd::view {

std::string default_page_dir() {
    const char* env = std::getenv("ERGBD_VIEWER_PAGE");
    for (const char* dir : {env, ERGBD_VIEWER_BUILD_PAGE, ERGBD_VIEWER_INSTALLED_PAGE}) {
        std::error_code error;
        if (dir && std::filesystem::is_regular_file(std::filesystem::path(dir) / "index.html", error)) return dir;
    }
    return {};
}

}  // namespace ergbd::view
