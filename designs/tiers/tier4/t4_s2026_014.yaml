name: t4_s2026_014
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [1, 6, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [1, 10, 0], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [5, 8, 0], rot: 1, color: red}
  - {id: b4, type: duplo_2x4, pos: [3, 6, 0], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [2, 6, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [2, 8, 1], rot: 0, color: blue}
  - {id: b7, type: duplo_2x4, pos: [2, 10, 1], rot: 0, color: blue}
  - {id: b8, type: duplo_2x4, pos: [3, 7, 2], rot: 1, color: blue}
