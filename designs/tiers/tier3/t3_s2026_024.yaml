name: t3_s2026_024
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [1, 2, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x2, pos: [4, 4, 0], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [0, 1, 1], rot: 0, color: yellow}
