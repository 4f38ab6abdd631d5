# ergbd's default adaptive policy (adapt::default_policy(), the paper's priorities). After each scan the first rule
# that holds chooses the next scan's sequence; with none, the fallback. A rule holds from when its signal passes
# its threshold until it passes back beyond its release; two switches are at least hold_scans apart.
sequences: [M3L45-gap, M3L45, M3L23, M2L45, M2L23]  # what the projector holds
fallback: M3L45-gap  # lines, then colour, a dark gap after each: on still scenes the most depth and colour
hold_scans: 3
rules:
  - name: power low                      # the LEDs at a third of their current: no stop, the projector runs on
    when: {signal: power, below: 0.2, release: 0.3}
    use: M3L45-gap
    led_current: 0.33
  - name: bus saturated                  # no colour flashes, which fill the bus
    when: {signal: bus_load, above: 0.95, release: 0.8}
    use: M2L45
  - name: fast motion                    # fewer lines: a scan in half the time, mm per scan
    when: {signal: motion_mm, above: 20, release: 10}
    use: M3L23
  - name: no colour wanted
    when: {signal: colour_wanted, below: 0.5}
    use: M2L45
