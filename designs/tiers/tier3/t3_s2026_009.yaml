name: t3_s2026_009
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 4, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x4, pos: [4, 3, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [4, 0, 0], rot: 0, color: red}
  - {id: b4, type: duplo_2x4, pos: [6, 1, 1], rot: 1, color: red}
