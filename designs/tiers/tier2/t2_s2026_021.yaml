name: t2_s2026_021
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [8, 2, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [8, 2, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [8, 2, 2], rot: 0, color: red}
  - {id: b4, type: duplo_2x2, pos: [8, 3, 3], rot: 0, color: blue}
  - {id: b5, type: duplo_2x4, pos: [9, 2, 4], rot: 1, color: blue}
