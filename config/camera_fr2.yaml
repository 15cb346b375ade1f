# TUM RGB-D freiburg2 Kinect, colour camera (the benchmark's published calibration). Same as --camera fr2.
camera:
  name: fr2
  width: 640
  height: 480
  fx: 520.908620
  fy: 521.007327
  cx: 325.141442
  cy: 249.701764
  k1: 0.231222
  k2: -0.784899
  p1: -0.003257
  p2: -0.000105
  k3: 0.917205
  depth_factor: 5000
