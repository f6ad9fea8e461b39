name: t2_s2026_021
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [0, 0, 2], rot: 0, color: red}
  - {id: b4, type: duplo_2x2, pos: [0, 1, 3], rot: 0, color: blue}
  - {id: b5, type: duplo_2x4, pos: [1, 0, 4], rot: 1, color: blue}
