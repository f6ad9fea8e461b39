name: t2_s2026_017
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [7, 3, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [7, 2, 1], rot: 0, color: blue}
  - {id: b3, type: duplo_2x2, pos: [7, 2, 2], rot: 0, color: red}
  - {id: b4, type: duplo_2x2, pos: [7, 2, 3], rot: 0, color: blue}
  - {id: b5, type: duplo_2x2, pos: [8, 3, 4], rot: 0, color: red}
