name: t4_s2026_020
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 3, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [5, 3, 0], rot: 1, color: red}
  - {id: b3, type: duplo_2x4, pos: [7, 3, 0], rot: 1, color: red}
  - {id: b4, type: duplo_2x4, pos: [9, 3, 0], rot: 1, color: red}
  - {id: b5, type: duplo_2x4, pos: [3, 4, 1], rot: 0, color: red}
  - {id: b6, type: duplo_2x4, pos: [7, 4, 1], rot: 0, color: red}
  - {id: b7, type: duplo_2x2, pos: [3, 4, 2], rot: 0, color: red}
  - {id: b8, type: duplo_2x2, pos: [9, 4, 2], rot: 0, color: red}
  - {id: b9, type: duplo_2x4, pos: [3, 4, 3], rot: 0, color: red}
  - {id: b10, type: duplo_2x4, pos: [7, 4, 3], rot: 0, color: red}
