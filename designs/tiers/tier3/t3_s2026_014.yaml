name: t3_s2026_014
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 3, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [0, 1, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [0, 3, 0], rot: 1, color: green}
  - {id: b4, type: duplo_2x4, pos: [4, 5, 0], rot: 0, color: green}
  - {id: b5, type: duplo_2x4, pos: [4, 1, 0], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [6, 5, 1], rot: 0, color: green}
  - {id: b7, type: duplo_2x4, pos: [0, 4, 1], rot: 0, color: green}
  - {id: b8, type: duplo_2x2, pos: [5, 0, 1], rot: 0, color: green}
  - {id: b9, type: duplo_2x4, pos: [2, 2, 1], rot: 0, color: green}
  - {id: b10, type: duplo_2x4, pos: [3, 1, 2], rot: 1, color: green}
  - {id: b11, type: duplo_2x4, pos: [9, 2, 2], rot: 1, color: green}
