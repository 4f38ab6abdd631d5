# ergbd session: what the projector ran. 'ergbd reconstruct' reads it beside a recording.
created: 1970-01-01T00:00:00Z
writer: ergbd simulate
rig: rig.yaml
sequences:
  - name: M3L45
    id_exposure_us: 270
    code_exposure_us: 0
    duration_us: 11550
