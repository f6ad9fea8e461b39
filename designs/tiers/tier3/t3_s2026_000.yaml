name: t3_s2026_000
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 5, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [4, 7, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [8, 7, 0], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [4, 6, 1], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [6, 5, 2], rot: 0, color: red}
  - {id: b6, type: duplo_2x2, pos: [4, 7, 2], rot: 0, color: green}
  - {id: b7, type: duplo_2x2, pos: [3, 6, 3], rot: 0, color: green}
  - {id: b8, type: duplo_2x2, pos: [3, 5, 4], rot: 0, color: green}
