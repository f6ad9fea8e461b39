name: t4_s2026_018
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 0], rot: 1, color: red}
  - {id: b3, type: duplo_2x2, pos: [2, 4, 0], rot: 0, color: red}
  - {id: b4, type: duplo_2x4, pos: [0, 2, 0], rot: 1, color: red}
  - {id: b5, type: duplo_2x4, pos: [0, 0, 1], rot: 1, color: red}
  - {id: b6, type: duplo_2x2, pos: [2, 4, 1], rot: 0, color: red}
  - {id: b7, type: duplo_2x4, pos: [4, 2, 1], rot: 1, color: red}
  - {id: b8, type: duplo_2x4, pos: [2, 0, 1], rot: 0, color: red}
  - {id: b9, type: duplo_2x4, pos: [0, 0, 2], rot: 0, color: red}
  - {id: b10, type: duplo_2x4, pos: [4, 0, 2], rot: 1, color: red}
  - {id: b11, type: duplo_2x2, pos: [4, 4, 2], rot: 0, color: red}
  - {id: b12, type: duplo_2x4, pos: [0, 2, 2], rot: 1, color: red}
  - {id: b13, type: duplo_2x4, pos: [1, 1, 3], rot: 0, color: blue}
  - {id: b14, type: duplo_2x4, pos: [1, 3, 3], rot: 0, color: blue}
