#pragma once
// The calibration target, as the paper's authors built it: a flat board with a symmetric grid of LEDs, and beside
// them (below, on a blank part of the board) the projector's own grid of circles. Beside, not among: a pixel that saw
// a bright LED is still bright-adapted when the circles come, and fires no event for them. Both blink, one after the
// other, locked to the projector's trigger, so that a recording tells the two grids apart by time alone and static
// texture and noise drop out:
//
//     0          projector_on_us        led_start_us     led_start_us + led_on_us          cycle_us
//     |-- circles --|-------- dark --------|------- LEDs -------|------------ dark ------------|
//     ^ TRIG_OUT rising edge (the circle pattern's exposure)
//
// The simulator builds its calibration recordings from this description and `ergbd calibrate` reads them with it.

#include <vector>

#include <opencv2/core/types.hpp>

namespace ergbd::rig {

struct CalibrationTarget {
    // The LED board.
    int led_rows = 6;
    int led_cols = 10;
    double led_pitch_mm = 33.5;  ///< the authors' board: 10 x 6 at 33.5 mm
    double led_radius_mm = 6;    ///< the lit disc of each LED's diffuser
    // The projected grid, in the projector's orthogonal coordinates (pattern/dmd.hpp): centred across the DMD and
    // below its middle, so that it lands below the LEDs.
    int circle_rows = 5;
    int circle_cols = 8;
    double circle_pitch = 90;      ///< orthogonal units between circle centres
    double circle_radius = 20;     ///< orthogonal units
    double circle_offset_y = 230;  ///< of the grid's centre below the DMD's centre, orthogonal units
    // The blink cycle.
    int cycle_us = 2000;
    int projector_on_us = 500;
    int led_start_us = 1000;
    int led_on_us = 500;

    /// The LED centres on the board (z = 0), row by row from the top left, mm.
    [[nodiscard]] std::vector<cv::Point3f> led_points() const;
    /// The circle centres in projector coordinates, row by row from the top left, each on a mirror's centre.
    [[nodiscard]] std::vector<cv::Point2f> circle_points() const;
};

}  // namespace ergbd::rig
