name: t1_s2026_023
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 1, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [1, 0, 1], rot: 0, color: green}
