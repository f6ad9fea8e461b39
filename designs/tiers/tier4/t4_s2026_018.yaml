name: t4_s2026_018
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [1, 3, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [1, 7, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [5, 5, 0], rot: 1, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [3, 3, 0], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x4, pos: [2, 4, 1], rot: 1, color: blue}
  - {id: b6, type: duplo_2x4, pos: [4, 4, 1], rot: 1, color: blue}
  - {id: b7, type: duplo_2x2, pos: [3, 5, 2], rot: 0, color: blue}
