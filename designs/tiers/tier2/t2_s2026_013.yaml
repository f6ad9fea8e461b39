name: t2_s2026_013
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 6, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x2, pos: [2, 6, 1], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [2, 5, 2], rot: 1, color: red}
  - {id: b4, type: duplo_2x2, pos: [1, 7, 3], rot: 0, color: red}
