# A WorkBenchMark task file (imported by brickcraft/bricks/workbench.py; see docs/reasoning.md).
# blocks: the assembled design, pos = the brick's centre (m, z up), rotation = [roll, pitch, yaw] (deg);
# a 16 mm stud lattice in x and y, 19.1 mm layers (layer k's centre at (k + 0.5) * 0.0191 m).
# A red 2x4 at the bottom, a blue and a green 2x2 on it, a yellow 2x4 turned 90 deg bridging them, a red 2x2 on top.
# Imported (shifted to start at stud 0, layer 0): base (0,1,0) rot 0, left (0,1,1), right (2,1,1),
# bridge (1,0,2) rot 1, top (1,1,3).
name: workbench_example
description: five Duplo bricks, one 2x4 turned a quarter
blocks:
  - {name: base, type: brick_4x2, color: red, pos: [0.112, 0.064, 0.00955], rotation: [0, 0, 0]}
  - {name: left, type: brick_2x2, color: blue, pos: [0.096, 0.064, 0.02865], rotation: [0, 0, 0]}
  - {name: right, type: brick_2x2, color: green, pos: [0.128, 0.064, 0.02865], rotation: [0, 0, 0]}
  - {name: bridge, type: brick_4x2, color: yellow, pos: [0.112, 0.064, 0.04775], rotation: [0, 0, 90]}
  - {name: top, type: brick_2x2, color: red, pos: [0.112, 0.064, 0.06685], rotation: [0, 0, 0]}
# where the bricks lie before assembly (the pick area): any yaw, upright
initial_blocks:
  - {name: base, type: brick_4x2, color: red, pos: [0.35, -0.30, 0.00955], rotation: [0, 0, 0]}
  - {name: left, type: brick_2x2, color: blue, pos: [0.42, -0.27, 0.00955], rotation: [0, 0, 30]}
  - {name: right, type: brick_2x2, color: green, pos: [0.47, -0.34, 0.00955], rotation: [0, 0, 0]}
  - {name: bridge, type: brick_4x2, color: yellow, pos: [0.55, -0.29, 0.00955], rotation: [0, 0, 90]}
  - {name: top, type: brick_2x2, color: red, pos: [0.60, -0.35, 0.00955], rotation: [0, 0, 45]}
