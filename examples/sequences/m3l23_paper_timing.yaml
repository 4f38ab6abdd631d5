# M3L23 with the paper's scan time (about 7.4 ms instead of the hardware's fastest 6.38 ms): the extra 1.02 ms is
# put after the blue pattern, where a real rig switches its LEDs back for the next scan. See docs/sequences.md.
name: M3L23-paper
mode: 3
depth: lines
count: 23
overrides:
  B: {period_us: 1255}
