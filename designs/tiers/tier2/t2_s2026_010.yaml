name: t2_s2026_010
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 5, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x4, pos: [5, 5, 1], rot: 1, color: green}
  - {id: b3, type: duplo_2x2, pos: [6, 7, 2], rot: 0, color: green}
  - {id: b4, type: duplo_2x2, pos: [7, 8, 3], rot: 0, color: green}
