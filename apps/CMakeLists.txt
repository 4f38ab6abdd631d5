# The ergbd command-line tool: one file per subcommand, each a thin layer over the library.
add_executable(ergbd
  ergbd/main.cpp
  ergbd/cmd_info.cpp
  ergbd/cmd_convert.cpp
  ergbd/cmd_patterns.cpp
  ergbd/cmd_projector.cpp
  ergbd/cmd_simulate.cpp
  ergbd/cmd_reconstruct.cpp
  ergbd/cmd_run.cpp
  ergbd/reconstruction_cli.cpp
  ergbd/cmd_compare.cpp
  ergbd/cmd_calibrate.cpp
  ergbd/cmd_calibrate_colour.cpp
  ergbd/cmd_evaluate.cpp
)
target_link_libraries(ergbd PRIVATE ergbd::ergbd CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(ergbd PRIVATE ${ERGBD_WARNINGS})
