# The ergbd library: one static library per stage of the data flow (a folder here and in include/ergbd/), each
# linked to the stages below it and to nothing above. ergbd::ergbd is all of them, for the tool and for users.
#
# The build enforces the layers: a stage's public headers reach the compiler through an include root of their own
# (build/include/<stage>/ergbd/<stage>, a link to include/ergbd/<stage>), so a stage sees the headers of the stages
# it links and no others, and an include that runs up a layer does not compile. Each public header is also compiled
# alone against its own stage (ergbd_<stage>_headers), so that a header no source of its stage includes is held to
# the same layers, and every header stands on its own. docs/architecture.md draws the layers.

# ergbd_stage(NAME [STAGES stage...] [PUBLIC target...] [PRIVATE target...] [NO_PYTHON]): the library ergbd::NAME
# from the sources in NAME/, on the stages it builds on (STAGES) and other libraries; NO_PYTHON: not in the module.
function(ergbd_stage name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_PYTHON" "" "STAGES;PUBLIC;PRIVATE")
  set(root ${PROJECT_BINARY_DIR}/include/${name})
  file(MAKE_DIRECTORY ${root}/ergbd)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/ergbd/${name} ${root}/ergbd/${name} SYMBOLIC)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  add_library(ergbd_${name} STATIC ${sources})
  add_library(ergbd::${name} ALIAS ergbd_${name})
  set_target_properties(ergbd_${name} PROPERTIES OUTPUT_NAME ergbd_${name})
  target_include_directories(ergbd_${name} PUBLIC ${root})
  list(TRANSFORM arg_STAGES PREPEND ergbd::)
  target_link_libraries(ergbd_${name} PUBLIC ${arg_STAGES} ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
  target_compile_options(ergbd_${name} PRIVATE ${ERGBD_WARNINGS})
  set_property(GLOBAL APPEND PROPERTY ERGBD_STAGES ergbd::${name})

  if(ERGBD_BUILD_PYTHON AND NOT arg_NO_PYTHON)
    # The stage again, position-independent, for the Python module (a shared object). Apart, so that the tool and
    # the benchmarks keep the code without -fPIC: it measured ~10% slower in the EVT 3.0 decoder and the tagger.
    list(TRANSFORM arg_STAGES REPLACE "^ergbd::(.*)$" "ergbd_\\1_pic" OUTPUT_VARIABLE pic_stages)
    add_library(ergbd_${name}_pic STATIC ${sources})
    set_target_properties(ergbd_${name}_pic PROPERTIES POSITION_INDEPENDENT_CODE ON)
    target_include_directories(ergbd_${name}_pic PUBLIC ${root})
    target_link_libraries(ergbd_${name}_pic PUBLIC ${pic_stages} ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
    target_compile_options(ergbd_${name}_pic PRIVATE ${ERGBD_WARNINGS})
    set_property(GLOBAL APPEND PROPERTY ERGBD_PIC_STAGES ergbd_${name}_pic)
  endif()

  file(GLOB_RECURSE headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/ergbd/${name}/*.hpp)
  set(checks)
  foreach(header ${headers})
    file(RELATIVE_PATH included ${PROJECT_SOURCE_DIR}/include ${header})
    string(MAKE_C_IDENTIFIER ${included} id)
    set(check ${PROJECT_BINARY_DIR}/header-checks/${id}.cpp)
    file(CONFIGURE OUTPUT ${check} CONTENT "#include \"${included}\"\n")
    list(APPEND checks ${check})
  endforeach()
  add_library(ergbd_${name}_headers OBJECT ${checks})
  target_link_libraries(ergbd_${name}_headers PRIVATE ergbd_${name})
  target_compile_options(ergbd_${name}_headers PRIVATE ${ERGBD_WARNINGS})
endfunction()

# The version the tool and the files it writes state.
add_library(ergbd_version INTERFACE)
target_include_directories(ergbd_version INTERFACE ${PROJECT_BINARY_DIR}/generated)

# Bottom: events and files; pictures; colour spaces and the colour response.
find_package(Threads REQUIRED)
ergbd_stage(io PUBLIC fmt::fmt ergbd_version
            PRIVATE Threads::Threads nlohmann_json::nlohmann_json flatbuffers::flatbuffers PkgConfig::LZ4 PkgConfig::ZSTD)
ergbd_stage(image STAGES io PUBLIC opencv_core PRIVATE opencv_imgproc opencv_imgcodecs)
ergbd_stage(colour PUBLIC opencv_core Eigen3::Eigen)
# What the rig is: the projector's sequences, and the camera, the projector and the pose between them.
ergbd_stage(pattern STAGES io image PRIVATE opencv_imgproc nlohmann_json::nlohmann_json yaml-cpp PkgConfig::HIDAPI)
ergbd_stage(rig STAGES pattern colour PRIVATE yaml-cpp opencv_core)
# On the rig: the digital twin, the trigger pulses to patterns, the depth tables.
ergbd_stage(sim STAGES rig image PRIVATE opencv_imgproc nlohmann_json::nlohmann_json yaml-cpp embree assimp::assimp)
ergbd_stage(trigger STAGES pattern)
ergbd_stage(depth STAGES rig)
# The reconstruction: events tagged, scans to frames, the stream that ties them.
ergbd_stage(tag STAGES trigger depth)
ergbd_stage(frames STAGES tag image PRIVATE opencv_imgproc)
ergbd_stage(reconstruct STAGES frames)
ergbd_stage(adapt STAGES pattern frames PRIVATE yaml-cpp)
# The live sensor: sources (recordings, growing files, pipes, the twin), the reconstruction and sinks on threads.
ergbd_stage(live STAGES reconstruct sim adapt PRIVATE nlohmann_json::nlohmann_json Threads::Threads)
# On it: its output as ROS topics, from a node or into a bag.
if(ERGBD_BUILD_ROS)
  ergbd_stage(ros STAGES live PUBLIC ergbd_ros_deps PRIVATE opencv_imgproc NO_PYTHON)
  # And in a browser: the topics over the Foxglove WebSocket protocol. websocketpp 0.8.2 compiles as C++17 only: its
  # one source file is built so, behind a header of standard types.
  ergbd_stage(view STAGES ros PUBLIC nlohmann_json::nlohmann_json PRIVATE Threads::Threads NO_PYTHON)
  set_source_files_properties(view/websocket_server.cpp PROPERTIES COMPILE_OPTIONS "-std=c++17"
                              COMPILE_DEFINITIONS ASIO_STANDALONE)
  # The page, from viewer/ by npm (cmake/viewer.cmake): where the tool finds it, built or installed.
  set_source_files_properties(view/page.cpp PROPERTIES COMPILE_DEFINITIONS
    "ERGBD_VIEWER_BUILD_PAGE=\"${ERGBD_VIEWER_PAGE}\";ERGBD_VIEWER_INSTALLED_PAGE=\"${CMAKE_INSTALL_FULL_DATADIR}/ergbd/viewer\"")
endif()
# Around it: metrics against ground truth, the ESL baseline and the comparison, calibration.
ergbd_stage(eval STAGES image colour PRIVATE opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json)
ergbd_stage(esl STAGES tag PRIVATE opencv_imgproc)
ergbd_stage(compare STAGES esl eval reconstruct PRIVATE opencv_imgproc)
ergbd_stage(calib STAGES reconstruct eval PRIVATE opencv_imgproc opencv_calib3d opencv_features2d)
# Adaptive policies judged in the twin: scenarios, each run with the policy and with every fixed sequence.
ergbd_stage(scenario STAGES live eval PRIVATE yaml-cpp opencv_imgproc NO_PYTHON)
set_source_files_properties(sim/scene.cpp PROPERTIES COMPILE_DEFINITIONS "ERGBD_BUNNY_PATH=\"${ERGBD_BUNNY_PATH}\"")

add_library(ergbd_lib INTERFACE)
get_property(stages GLOBAL PROPERTY ERGBD_STAGES)
target_link_libraries(ergbd_lib INTERFACE ${stages})
add_library(ergbd::ergbd ALIAS ergbd_lib)
if(ERGBD_BUILD_PYTHON)
  add_library(ergbd_lib_pic INTERFACE)
  get_property(pic_stages GLOBAL PROPERTY ERGBD_PIC_STAGES)
  target_link_libraries(ergbd_lib_pic INTERFACE ${pic_stages})
endif()
