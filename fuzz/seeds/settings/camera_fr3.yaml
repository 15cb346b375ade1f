# TUM RGB-D freiburg3 Kinect: images are already undistorted. Same as --camera fr3; also the sim's default camera.
camera:
  name: fr3
  width: 640
  height: 480
  fx: 535.4
  fy: 539.2
  cx: 320.1
  cy: 247.6
  k1: 0
  k2: 0
  p1: 0
  p2: 0
  k3: 0
  depth_factor: 5000
