name: t2_s2026_003
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [8, 7, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [9, 7, 1], rot: 0, color: blue}
  - {id: b3, type: duplo_2x2, pos: [9, 7, 2], rot: 0, color: red}
  - {id: b4, type: duplo_2x2, pos: [9, 7, 3], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x2, pos: [8, 8, 4], rot: 0, color: yellow}
