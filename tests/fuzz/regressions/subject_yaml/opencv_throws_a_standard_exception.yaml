%YAML:1.0
---
qpper_arm_length: u
]mi_seþÿÿºgment: forearm
side: right
forward: !!opvne#m-atrix
   rows: 3
   :1ÿÿÿÿ., 0. ]÷