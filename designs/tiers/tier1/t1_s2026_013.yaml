name: t1_s2026_013
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [2, 6, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [4, 5, 1], rot: 0, color: green}
