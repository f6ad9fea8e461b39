name: t3_s2026_021
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [5, 4, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [1, 4, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [5, 7, 1], rot: 0, color: blue}
  - {id: b5, type: duplo_2x2, pos: [5, 5, 1], rot: 0, color: blue}
