%YAML:1.0
---
upper_arm_length: 2.9999999999999999e-01
forearm_length: 2.6000000000000001e-01
shoulder: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 1.7999999999999999e-01, 0., 1.0500000000000000e+00 ]
imu_segment: forearm
side: right
forward: !!opencv-matrix
   rows: 3
   cols: 1
   dt: d
   data: [ 0., 1., 0. ]
