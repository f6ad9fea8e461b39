name: t4_s2026_008
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [2, 0, 0], rot: 1, color: red}
  - {id: b3, type: duplo_2x4, pos: [4, 0, 0], rot: 1, color: red}
  - {id: b4, type: duplo_2x4, pos: [6, 0, 0], rot: 1, color: red}
  - {id: b5, type: duplo_2x4, pos: [8, 0, 0], rot: 1, color: red}
  - {id: b6, type: duplo_2x4, pos: [10, 0, 0], rot: 1, color: red}
  - {id: b7, type: duplo_2x4, pos: [0, 1, 1], rot: 0, color: blue}
  - {id: b8, type: duplo_2x4, pos: [4, 1, 1], rot: 0, color: blue}
  - {id: b9, type: duplo_2x4, pos: [8, 1, 1], rot: 0, color: blue}
  - {id: b10, type: duplo_2x2, pos: [0, 1, 2], rot: 0, color: blue}
  - {id: b11, type: duplo_2x4, pos: [2, 1, 2], rot: 0, color: blue}
  - {id: b12, type: duplo_2x4, pos: [6, 1, 2], rot: 0, color: blue}
  - {id: b13, type: duplo_2x2, pos: [10, 1, 2], rot: 0, color: blue}
