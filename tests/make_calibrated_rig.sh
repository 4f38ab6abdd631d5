#!/bin/sh
# The calibrated rig of the tests that reconstruct as a real rig would: 6 poses of the blinking board, simulated and
# calibrated as a user does (the README's calibration), written to DIR/calibrated.yaml.
set -eu
ergbd=$1
dir=$2
rm -rf "$dir"
"$ergbd" simulate --scene calibration --poses 6 --duration 0.02 --out "$dir/set" > /dev/null 2>&1
"$ergbd" calibrate "$dir/set" --out "$dir/calibrated.yaml"
rm -rf "$dir/set"
