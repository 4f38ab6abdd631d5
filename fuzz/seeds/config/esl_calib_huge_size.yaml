%YAML:1.0
---
img_shape: [ 480., 640. ]
cam_K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 800., 0., 3.1950000000000000e+02, 0., 800.,
       2.3950000000000000e+02, 0., 0., 1. ]
cam_kc: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -8.0000000000000002e-02, 2.0000000000000000e-02, 0., 0., 0. ]
cam_pixel_pitch_um: 15.
proj_shape: [ 1333333333333333333140., 1824. ]
proj_units: "DMD orthogonal units (half a mirror column, 5.4 um); 1824 x 1140"
proj_K: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2.1887999999999997e+03, 0., 9.1150000000000000e+02, 0.,
       2.1887999999999997e+03, 5.6950000000000000e+02, 0., 0., 1. ]
proj_kc: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 2.0000000000000000e-02, 0., 0., 0., 0. ]
R: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 9.8058067569092011e-01,0., 1.9611613513818402e-01, 0., 1.,
       0., -1.9611613513818402e-01, 0., 9.8058067569092011e-01 ]
T: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ -1.1766968108291042e+02, 0., 2.3533936216582081e+01 ]
led_power_rgb: [ 8.4999999999999998e-01, 1., 7.5000000000000000e-01 ]
sensor_response_rgb: [ 9.0000000000000002e-01, 1.,
    6.5000000000000002e-01 ]
