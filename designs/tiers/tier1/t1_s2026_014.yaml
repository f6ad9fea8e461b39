name: t1_s2026_014
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [2, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [0, 1, 1], rot: 0, color: green}
