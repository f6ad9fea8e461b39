name: t1_s2026_006
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [1, 0, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: green}
