name: desk
ambient: 0.02
flicker_hz: 100
flicker_depth: 0.2
objects:
  - type: plane
    center: [0, 0, 700]
    normal: [0, 0, -1]
    size: [800, 600]
  - type: box
    center: [-100, 50, 550]
    size: [80, 80, 80]
    albedo: [0.6, 0.2, 0.1]
  - type: sphere
    center: [100, 0, 600]
    radius: 40
    motion:
      velocity: [200, 0, 0]
  - type: cylinder
    base: [0, 100, 650]
    axis: [0, -1, 0]
    radius: 30
    height: 60
  - type: mesh
    file: missing.ply
    scale: 1000
    center: [0, 40, 650]
    motion:
      keyframes:
        - {t: 0.0, translation: [0, 0, 0]}
        - {t: 0.1, translation: [50, 0, 0], rotation_deg: [0, 45, 0]}
