space: spatial
mechanism: parallel
units:
  length: m
  force: N
target:
  stiffness:
  - [2000.0, 0.0, 0.0, 0.0, 200.0, 0.0]
  - [0.0, 2000.0, 0.0, -200.0, 0.0, 0.0]
  - [0.0, 0.0, 5000.0, 0.0, 0.0, 0.0]
  - [0.0, -200.0, 0.0, 40.0, 0.0, 0.0]
  - [200.0, 0.0, 0.0, 0.0, 40.0, 0.0]
  - [0.0, 0.0, 0.0, 0.0, 0.0, 30.0]
springs:
- name: S1
  type: line
  point: [0.0, 0.0, 0.1]
  direction: [1.0, 0.0, 0.0]
  stiffness: 2000.0000000000002
  attachments:
  - [-0.04743416490252569, 0.0, 0.1]
  - [0.04743416490252569, 0.0, 0.1]
- name: S2
  type: line
  point: [0.0, -0.0, 0.1]
  direction: [0.0, 1.0, 0.0]
  stiffness: 2000.0000000000002
  attachments:
  - [0.0, -0.04743416490252569, 0.1]
  - [0.0, 0.04743416490252569, 0.1]
- name: S3
  type: line
  point: [0.0, 0.0, 0.0]
  direction: [0.0, 0.0, 1.0]
  stiffness: 5000.0
  attachments:
  - [0.0, 0.0, -0.04743416490252569]
  - [0.0, 0.0, 0.04743416490252569]
- name: S4
  type: torsional
  direction: [1.0, 0.0, 0.0]
  stiffness: 19.999999999999993
- name: S5
  type: torsional
  direction: [0.0, 1.0, 0.0]
  stiffness: 19.999999999999993
- name: S6
  type: torsional
  direction: [0.0, 0.0, 1.0]
  stiffness: 30.0
