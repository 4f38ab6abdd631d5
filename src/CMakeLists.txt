# The ergbd library: everything the command-line tool does, usable from C++.
add_library(ergbd_lib
  calib/calibrate.cpp
  calib/colour.cpp
  calib/target.cpp
  colour/response.cpp
  compare/compare.cpp
  decode/sequencer.cpp
  depth/lookup.cpp
  esl/esl.cpp
  eval/metrics.cpp
  frames/images.cpp
  frames/rate_frames.cpp
  frames/scan_frames.cpp
  io/byte_source.cpp
  io/csv_reader.cpp
  io/csv_writer.cpp
  io/dat_reader.cpp
  io/dat_writer.cpp
  io/formats.cpp
  io/percent_header.cpp
  io/raw/decoder.cpp
  io/raw/evt2.cpp
  io/raw/evt21.cpp
  io/raw/evt3.cpp
  io/raw/header.cpp
  io/raw/raw_reader.cpp
  io/raw/raw_writer.cpp
  io/reader.cpp
  io/recording_stats.cpp
  io/random_events.cpp
  io/writer.cpp
  pattern/export.cpp
  pattern/lightcrafter.cpp
  pattern/render.cpp
  pattern/sequence.cpp
  reconstruct/reconstructor.cpp
  reconstruct/run.cpp
  rig/rig.cpp
  sim/calibration.cpp
  sim/output.cpp
  sim/scene.cpp
  sim/sensor.cpp
  sim/simulate.cpp
  sim/view.cpp
  tag/tagged_events.cpp
  tag/tagger.cpp
)
add_library(ergbd::ergbd ALIAS ergbd_lib)
set_target_properties(ergbd_lib PROPERTIES OUTPUT_NAME ergbd)
target_include_directories(ergbd_lib
  PUBLIC ${PROJECT_SOURCE_DIR}/include ${PROJECT_BINARY_DIR}/generated
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ergbd_lib PUBLIC fmt::fmt opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d opencv_features2d Eigen3::Eigen PRIVATE yaml-cpp PkgConfig::HIDAPI nlohmann_json::nlohmann_json embree assimp::assimp)
target_compile_options(ergbd_lib PRIVATE ${ERGBD_WARNINGS})
set_source_files_properties(sim/scene.cpp PROPERTIES COMPILE_DEFINITIONS "ERGBD_BUNNY_PATH=\"${ERGBD_BUNNY_PATH}\"")
