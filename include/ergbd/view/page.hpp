#pragma once
// Where the viewer's page is: the folder of index.html and its script that the build makes from viewer/ (npm).

#include <string>

namespace ergbd::view {

/// $ERGBD_VIEWER_PAGE if set, else the build tree's page, else the installed one (share/ergbd/viewer): the first
/// that holds index.html. Empty if none does (the build had no npm).
[[nodiscard]] std::string default_page_dir();

}  // namespace ergbd::view
