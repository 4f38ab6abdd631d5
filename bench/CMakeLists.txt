find_package(benchmark REQUIRED)
add_executable(ergbd_bench bench_decode.cpp bench_esl.cpp bench_live.cpp bench_reconstruct.cpp bench_simulate.cpp)
if(ERGBD_BUILD_ROS)
  target_sources(ergbd_bench PRIVATE bench_ros.cpp)
endif()
target_link_libraries(ergbd_bench PRIVATE ergbd::ergbd benchmark::benchmark flatbuffers::flatbuffers PkgConfig::LZ4
                                          PkgConfig::ZSTD)
# The AEDAT 4.0 input is written by the tests' file builder.
target_include_directories(ergbd_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
target_compile_options(ergbd_bench PRIVATE ${ERGBD_WARNINGS})
target_compile_definitions(ergbd_bench PRIVATE ERGBD_REAL_DATA_DIR="${ERGBD_SHARED_DIR}/data/real")
