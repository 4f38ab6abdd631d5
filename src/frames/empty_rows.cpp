#include "scan_passes.hpp"

namespace ergbd::frames {

// Emptied whole, each stripe its rows as the first pass begins: a sequential fill costs less than emptying only
// what the scan before wrote.
void empty_rows(Frame& scan, int y0, int y1) {
    if (!scan.depth.empty()) scan.depth.rowRange(y0, y1).setTo(0);
    if (!scan.points.empty()) scan.points.rowRange(y0, y1).setTo(cv::Scalar::all(0));
    if (!scan.colour.empty()) scan.colour.rowRange(y0, y1).setTo(cv::Scalar::all(-1));
    if (!scan.temporal.empty()) scan.temporal.rowRange(y0, y1).setTo(-1);
}

}  // namespace ergbd::frames
