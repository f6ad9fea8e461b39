name: t3_s2026_000
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [1, 0, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [1, 2, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [5, 2, 0], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [1, 1, 1], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [3, 0, 2], rot: 0, color: red}
  - {id: b6, type: duplo_2x2, pos: [1, 2, 2], rot: 0, color: green}
  - {id: b7, type: duplo_2x2, pos: [0, 1, 3], rot: 0, color: green}
  - {id: b8, type: duplo_2x2, pos: [0, 0, 4], rot: 0, color: green}
