name: t2_s2026_018
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [1, 0, 1], rot: 1, color: blue}
  - {id: b3, type: duplo_2x4, pos: [0, 2, 2], rot: 0, color: red}
