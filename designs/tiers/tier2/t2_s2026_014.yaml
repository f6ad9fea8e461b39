name: t2_s2026_014
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [7, 7, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [7, 6, 1], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [6, 6, 2], rot: 0, color: yellow}
