name: t4_s2026_004
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [8, 3, 0], rot: 1, color: blue}
  - {id: b2, type: duplo_2x2, pos: [8, 7, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x2, pos: [8, 3, 1], rot: 0, color: blue}
  - {id: b4, type: duplo_2x4, pos: [8, 5, 1], rot: 1, color: blue}
  - {id: b5, type: duplo_2x4, pos: [8, 3, 2], rot: 1, color: blue}
  - {id: b6, type: duplo_2x2, pos: [8, 7, 2], rot: 0, color: blue}
  - {id: b7, type: duplo_2x2, pos: [8, 3, 3], rot: 0, color: blue}
  - {id: b8, type: duplo_2x4, pos: [8, 5, 3], rot: 1, color: blue}
