name: t4_s2026_016
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [8, 0, 0], rot: 0, color: green}
  - {id: b4, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: green}
  - {id: b5, type: duplo_2x4, pos: [2, 0, 1], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [6, 0, 1], rot: 0, color: green}
  - {id: b7, type: duplo_2x2, pos: [10, 0, 1], rot: 0, color: green}
  - {id: b8, type: duplo_2x4, pos: [0, 0, 2], rot: 0, color: green}
  - {id: b9, type: duplo_2x4, pos: [4, 0, 2], rot: 0, color: green}
  - {id: b10, type: duplo_2x4, pos: [8, 0, 2], rot: 0, color: green}
  - {id: b11, type: duplo_2x2, pos: [0, 0, 3], rot: 0, color: green}
  - {id: b12, type: duplo_2x4, pos: [2, 0, 3], rot: 0, color: green}
  - {id: b13, type: duplo_2x4, pos: [6, 0, 3], rot: 0, color: green}
  - {id: b14, type: duplo_2x2, pos: [10, 0, 3], rot: 0, color: green}
