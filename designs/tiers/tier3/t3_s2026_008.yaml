name: t3_s2026_008
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 2, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [2, 1, 1], rot: 0, color: yellow}
