name: t3_s2026_022
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 1, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [2, 5, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [0, 5, 0], rot: 1, color: red}
  - {id: b4, type: duplo_2x4, pos: [0, 5, 1], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x2, pos: [6, 0, 1], rot: 0, color: yellow}
