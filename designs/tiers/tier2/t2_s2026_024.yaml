name: t2_s2026_024
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [2, 8, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x4, pos: [2, 9, 1], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [3, 7, 2], rot: 1, color: red}
  - {id: b4, type: duplo_2x2, pos: [3, 8, 3], rot: 0, color: red}
  - {id: b5, type: duplo_2x2, pos: [3, 8, 4], rot: 0, color: blue}
