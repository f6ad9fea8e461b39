name: t2_s2026_000
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [7, 5, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x4, pos: [8, 4, 1], rot: 0, color: red}
  - {id: b3, type: duplo_2x2, pos: [10, 4, 2], rot: 0, color: red}
