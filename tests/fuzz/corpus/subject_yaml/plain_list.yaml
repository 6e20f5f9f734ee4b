%YAML:1.0
---
upper_arm_length: 0.3
forearm_length: 0.25
shoulder: [0, 0, 1.4]
imu_segment: upper_arm
