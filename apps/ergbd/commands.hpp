#pragma once
// The subcommands of the ergbd tool. Each adds itself to the app; its callback does the work through the library.

#include <stdexcept>

#include <CLI/CLI.hpp>

namespace ergbd::cli {

void add_info_command(CLI::App& app);
void add_convert_command(CLI::App& app);
void add_patterns_command(CLI::App& app);
void add_projector_command(CLI::App& app);
void add_simulate_command(CLI::App& app);
void add_reconstruct_command(CLI::App& app);
void add_run_command(CLI::App& app);
void add_view_command(CLI::App& app);  // with ROS (the viewer)
void add_evaluate_command(CLI::App& app);
void add_evaluate_adaptive_command(CLI::App& app);
void add_compare_command(CLI::App& app);
void add_calibrate_command(CLI::App& app);
void add_calibrate_colour_command(CLI::App& app);

/// Thrown by a subcommand that has printed its own report and must end the program with this code.
struct ExitCode {
    int code;
};

}  // namespace ergbd::cli
