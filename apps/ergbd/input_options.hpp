#pragma once
// The options every subcommand that reads a recording shares: --input-format and --geometry.

#include <optional>
#include <string>

#include "commands.hpp"
#include "ergbd/io/reader.hpp"

namespace ergbd::cli {

struct InputOptions {
    std::string format;
    std::string geometry;

    void add_to(CLI::App& cmd) {
        cmd.add_option(
               "--input-format", format,
               "Read the input as evt2, evt21, evt3, dat, csv or aedat4 instead of detecting it (for headerless "
               "data)")
            ->check(CLI::IsMember({"evt2", "evt21", "evt3", "dat", "csv", "aedat4"}, CLI::ignore_case));
        cmd.add_option("--geometry", geometry,
                       "Sensor size WIDTHxHEIGHT, overriding what the file states or implies (e.g. 640x480)");
    }

    [[nodiscard]] ReaderOptions reader_options() const {
        ReaderOptions o;
        if (!format.empty()) o.format = parse_format_name(format);
        if (!geometry.empty()) o.geometry = parse_geometry(geometry);
        return o;
    }
};

}  // namespace ergbd::cli
