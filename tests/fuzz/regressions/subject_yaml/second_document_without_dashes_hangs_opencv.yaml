%YAML:1.0
---%YAML:1.0
-!--
upper_arm_length: 2.9999000000000000
upper_arm_lengtsegment: uppee-02
forearm_ler_angr]
imu_setgm