name: t3_s2026_018
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 4, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x4, pos: [1, 2, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [1, 6, 0], rot: 0, color: green}
  - {id: b4, type: duplo_2x2, pos: [0, 8, 0], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [5, 1, 0], rot: 0, color: green}
  - {id: b6, type: duplo_2x2, pos: [2, 9, 0], rot: 0, color: green}
  - {id: b7, type: duplo_2x4, pos: [3, 3, 1], rot: 0, color: green}
  - {id: b8, type: duplo_2x4, pos: [4, 5, 1], rot: 1, color: green}
