name: t2_s2026_009
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [1, 1, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [1, 1, 1], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [0, 1, 2], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [0, 0, 3], rot: 0, color: green}
