name: t2_s2026_015
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 7, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [5, 7, 1], rot: 0, color: blue}
  - {id: b3, type: duplo_2x4, pos: [2, 7, 2], rot: 0, color: yellow}
