%YAML:1.0
---
upper_arm_length: 0.3
...
- x
