name: t2_s2026_007
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [6, 6, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [6, 6, 1], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [6, 7, 2], rot: 0, color: red}
  - {id: b4, type: duplo_2x2, pos: [7, 6, 3], rot: 0, color: blue}
