// ergbd: the command-line tool.

#include <cstdio>
#include <exception>
#include <stdexcept>

#include <fmt/format.h>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "commands.hpp"
#include "ergbd/io/errors.hpp"
#include "ergbd/pattern/sequence.hpp"
#include "ergbd/version.hpp"

int main(int argc, char** argv) {
#if defined(__GLIBC__)
    // Frames, batches and images are megabytes each, made and dropped every scan: served from mmap by default, each
    // one costs a page fault per 4 KiB (on this project's VM, 14% of a reconstruction). Keep them on the heap.
    mallopt(M_MMAP_THRESHOLD, 512 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
    CLI::App app{
        "ergbd: colour and depth (RGB-D) at kilohertz rates from a monochrome event camera and a DLP projector, by "
        "the E-RGB-D method. Reads and writes Prophesee RAW (EVT 2.0, 2.1, 3.0), DAT and CSV recordings.",
        "ergbd"};
    app.set_version_flag("--version", std::string("ergbd ") + ergbd::kVersion);
    app.require_subcommand(1);
    app.footer(
        "Exit status: 0 success; 1 the run failed (a file could not be written, a result failed its checks); 2 bad "
        "input (an option, a missing or malformed file, a recording that cannot be told apart).");
    app.get_formatter()->column_width(34);
    ergbd::cli::add_info_command(app);
    ergbd::cli::add_convert_command(app);
    ergbd::cli::add_patterns_command(app);
    ergbd::cli::add_projector_command(app);
    ergbd::cli::add_simulate_command(app);
    ergbd::cli::add_reconstruct_command(app);
    ergbd::cli::add_run_command(app);
#if ERGBD_WITH_ROS
    ergbd::cli::add_view_command(app);
#endif
    ergbd::cli::add_evaluate_command(app);
    ergbd::cli::add_evaluate_adaptive_command(app);
    ergbd::cli::add_compare_command(app);
    ergbd::cli::add_calibrate_command(app);
    ergbd::cli::add_calibrate_colour_command(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);  // prints the help, the version or the error
        return code == 0 ? 0 : 2;
    } catch (const ergbd::cli::ExitCode& e) {
        return e.code;
    } catch (const ergbd::pattern::SequenceError& e) {
        fmt::print(stderr, "ergbd: error: {}\n", e.what());
        return 2;
    } catch (const ergbd::InputError& e) {
        fmt::print(stderr, "ergbd: error: {}\n", e.what());
        return 2;
    } catch (const std::invalid_argument& e) {  // options that cannot work together, sequences no trigger tells apart
        fmt::print(stderr, "ergbd: error: {}\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        fmt::print(stderr, "ergbd: error: {}\n", e.what());
        return 1;
    }
    return 0;
}
