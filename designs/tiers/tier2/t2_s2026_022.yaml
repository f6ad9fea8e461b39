name: t2_s2026_022
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x4, pos: [0, 0, 1], rot: 1, color: green}
  - {id: b3, type: duplo_2x2, pos: [1, 2, 2], rot: 0, color: blue}
