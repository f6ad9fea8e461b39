name: t1_s2026_012
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [2, 0, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [0, 2, 1], rot: 0, color: yellow}
