name: t2_s2026_005
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [2, 0, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [2, 2, 1], rot: 1, color: red}
  - {id: b3, type: duplo_2x4, pos: [0, 3, 2], rot: 0, color: yellow}
