#pragma once
// Pictures of a sequence's patterns: the native images the DMD takes, previews in orthogonal geometry (as the
// surface sees them), and a contact sheet of the whole sequence.

#include <opencv2/core.hpp>

#include "ergbd/pattern/sequence.hpp"

namespace ergbd::pattern {

/// Pattern p as the DMD takes it: 1140 rows x 912 columns, 255 where the mirror is on.
cv::Mat1b render_native(const Sequence& seq, int p);

/// A native image in orthogonal geometry, 1140 x 1824: each cell shows the mirror whose diamond covers it, so
/// lines are straight (to half a column) and dots square, as on the surface.
cv::Mat1b render_preview(const cv::Mat1b& native);

/// Every pattern of the sequence in order, each tinted with its LED's colour and labelled with its name and
/// exposure, `columns` to a row.
cv::Mat3b contact_sheet(const Sequence& seq, int columns = 8);

/// The BGR colour of an LED in pictures (blue a little lighter than the LED, to be seen).
cv::Vec3b led_colour(Led led);

}  // namespace ergbd::pattern
