name: t2_s2026_020
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 3, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [3, 5, 1], rot: 0, color: blue}
  - {id: b3, type: duplo_2x2, pos: [3, 4, 2], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [2, 4, 3], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [3, 5, 4], rot: 0, color: yellow}
