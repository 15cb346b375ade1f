# TUM RGB-D freiburg1 Kinect, colour camera (the benchmark's published calibration). Same as --camera fr1.
camera:
  name: fr1
  width: 640
  height: 480
  fx: 517.306408
  fy: 516.469215
  cx: 318.643040
  cy: 255.313989
  k1: 0.262383
  k2: -0.953104
  p1: -0.005358
  p2: 0.002628
  k3: 1.163314
  depth_factor: 5000
