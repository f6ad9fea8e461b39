name: t4_s2026_002
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 6, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x4, pos: [5, 10, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [9, 10, 0], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [7, 6, 0], rot: 0, color: green}
  - {id: b5, type: duplo_2x4, pos: [5, 6, 1], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [9, 6, 1], rot: 1, color: green}
  - {id: b7, type: duplo_2x4, pos: [7, 10, 1], rot: 0, color: green}
  - {id: b8, type: duplo_2x4, pos: [5, 8, 1], rot: 1, color: green}
  - {id: b9, type: duplo_2x4, pos: [6, 7, 2], rot: 1, color: red}
  - {id: b10, type: duplo_2x4, pos: [8, 7, 2], rot: 1, color: red}
  - {id: b11, type: duplo_2x2, pos: [7, 8, 3], rot: 0, color: green}
