name: t3_s2026_004
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x4, pos: [0, 2, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [3, 1, 1], rot: 1, color: yellow}
