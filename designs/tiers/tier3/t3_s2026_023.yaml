name: t3_s2026_023
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 5, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [1, 3, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x4, pos: [2, 4, 1], rot: 0, color: blue}
