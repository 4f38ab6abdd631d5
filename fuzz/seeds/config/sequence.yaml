name: my-scan
mode: 3
depth: lines
count: 45
spread: normal
line_width: 3
colour: solid
exposure_us: 235
id_exposure_us: 270
overrides:
  D1: {exposure_us: 500, period_us: 800, led: blue}
