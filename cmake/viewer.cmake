# The viewer's page (docs/viewer.md): viewer/ is an npm project (three.js, the Foxglove protocol's client and ROS 1
# decoding; TypeScript checked, esbuild bundled). `npm ci` installs its lockfile's packages into viewer/node_modules
# when the lockfile changes; the page is built into ${ERGBD_VIEWER_PAGE} and installed to share/ergbd/viewer.
include(GNUInstallDirs)
set(ERGBD_VIEWER_PAGE "${PROJECT_BINARY_DIR}/viewer/page")
if(NOT ERGBD_BUILD_VIEWER)
  return()
endif()
find_program(ERGBD_NPM npm)
find_program(ERGBD_NODE node)
if(NOT ERGBD_NPM OR NOT ERGBD_NODE)
  message(WARNING "npm or node not found (scripts/install-deps installs them): the viewer's page is not built")
  set(ERGBD_BUILD_VIEWER OFF)
  return()
endif()

set(viewer ${PROJECT_SOURCE_DIR}/viewer)
set(installed ${viewer}/node_modules/.package-lock.json)  # npm writes it last
add_custom_command(OUTPUT ${installed}
  COMMAND ${ERGBD_NPM} ci --no-audit --no-fund --loglevel=error
  WORKING_DIRECTORY ${viewer}
  DEPENDS ${viewer}/package.json ${viewer}/package-lock.json
  COMMENT "viewer: npm ci (the page's packages, as the lockfile says)")
file(GLOB viewer_sources CONFIGURE_DEPENDS ${viewer}/src/*)
add_custom_command(OUTPUT ${ERGBD_VIEWER_PAGE}/main.js ${ERGBD_VIEWER_PAGE}/index.html
  COMMAND ${viewer}/node_modules/.bin/tsc --noEmit -p ${viewer}
  COMMAND ${ERGBD_NODE} ${viewer}/build.mjs ${ERGBD_VIEWER_PAGE}
  WORKING_DIRECTORY ${viewer}
  DEPENDS ${installed} ${viewer_sources} ${viewer}/build.mjs ${viewer}/tsconfig.json
  COMMENT "viewer: the page, type-checked and bundled")
add_custom_target(ergbd_viewer_page ALL DEPENDS ${ERGBD_VIEWER_PAGE}/main.js)
install(DIRECTORY ${ERGBD_VIEWER_PAGE}/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ergbd/viewer COMPONENT viewer)
