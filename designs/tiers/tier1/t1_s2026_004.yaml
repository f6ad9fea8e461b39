name: t1_s2026_004
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 5, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [7, 4, 1], rot: 0, color: yellow}
