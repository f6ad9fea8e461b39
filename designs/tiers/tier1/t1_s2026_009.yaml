name: t1_s2026_009
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [6, 4, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [8, 3, 1], rot: 0, color: green}
