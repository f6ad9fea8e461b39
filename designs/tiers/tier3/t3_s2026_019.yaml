name: t3_s2026_019
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [2, 1, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [0, 0, 1], rot: 0, color: blue}
  - {id: b4, type: duplo_2x4, pos: [1, 2, 1], rot: 1, color: blue}
