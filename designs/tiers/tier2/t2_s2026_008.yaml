name: t2_s2026_008
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 2, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x2, pos: [0, 2, 1], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [0, 1, 2], rot: 1, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [0, 0, 3], rot: 0, color: yellow}
