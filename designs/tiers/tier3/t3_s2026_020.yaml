name: t3_s2026_020
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [2, 4, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x2, pos: [4, 5, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [3, 2, 0], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [1, 8, 0], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [3, 0, 0], rot: 0, color: green}
  - {id: b6, type: duplo_2x4, pos: [3, 2, 1], rot: 0, color: green}
  - {id: b7, type: duplo_2x4, pos: [3, 7, 1], rot: 1, color: green}
  - {id: b8, type: duplo_2x2, pos: [1, 7, 1], rot: 0, color: green}
  - {id: b9, type: duplo_2x4, pos: [0, 8, 2], rot: 0, color: green}
