name: t3_s2026_011
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [1, 3, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x4, pos: [3, 3, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x4, pos: [7, 1, 0], rot: 1, color: blue}
  - {id: b4, type: duplo_2x4, pos: [3, 0, 1], rot: 1, color: blue}
  - {id: b5, type: duplo_2x2, pos: [6, 2, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x2, pos: [1, 2, 1], rot: 0, color: blue}
  - {id: b7, type: duplo_2x4, pos: [6, 4, 1], rot: 1, color: blue}
  - {id: b8, type: duplo_2x4, pos: [0, 2, 2], rot: 0, color: blue}
  - {id: b9, type: duplo_2x4, pos: [2, 3, 3], rot: 1, color: blue}
  - {id: b10, type: duplo_2x4, pos: [3, 4, 4], rot: 1, color: blue}
