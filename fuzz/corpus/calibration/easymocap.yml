3%YAML:1.0
---
names:
  - "01"
  - "02"
K_01: !!opencv-matrix
  rows: 3
  cols: 3
  dt: d
  data: [1000.0, 0.0, 512.0, 0.0, 1001.5, 384.0, 0.0, 0.0, 1.0]
dist_01: !!opencv-matrix
  rows: 1
  cols: 5
  dt: d
  data: [-0.1, 0.01, 0.0, 0.0, 0.0]
H_01: 768
W_01: 1024
K_02: !!opencv-matrix
  rows: 3
  cols: 3
  dt: d
  data: [900.0, 0.0, 500.0, 0.0, 900.0, 380.0, 0.0, 0.0, 1.0]
D_02: !!opencv-matrix
  rows: 1
  cols: 5
  dt: d
  data: [0.0, 0.0, 0.0, 0.0, 0.0]

----8<----
%YAML:1.0
---
names:
  - "01"
  - "02"
Rot_01: !!opencv-matrix
  rows: 3
  cols: 3
  dt: d
  data: [0.877583, -0.479426, 0.0, 0.479426, 0.877583, 0.0, 0.0, 0.0, 1.0]
R_01: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  data: [0.0, 0.0, 0.5]
T_01: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  data: [0.1, -0.2, 3.0]
R_02: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  data: [0.0, 0.0, 0.5]
T_02: !!opencv-matrix
  rows: 3
  cols: 1
  dt: d
  data: [1.0, 0.0, 2.5]
