name: t4_s2026_005
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 1, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [0, 5, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [0, 9, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [1, 1, 1], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x2, pos: [1, 5, 1], rot: 0, color: yellow}
  - {id: b6, type: duplo_2x2, pos: [1, 9, 1], rot: 0, color: yellow}
  - {id: b7, type: duplo_2x2, pos: [1, 1, 2], rot: 0, color: yellow}
  - {id: b8, type: duplo_2x2, pos: [1, 5, 2], rot: 0, color: yellow}
  - {id: b9, type: duplo_2x2, pos: [1, 9, 2], rot: 0, color: yellow}
  - {id: b10, type: duplo_2x4, pos: [1, 2, 3], rot: 1, color: yellow}
  - {id: b11, type: duplo_2x4, pos: [1, 6, 3], rot: 1, color: yellow}
  - {id: b12, type: duplo_2x2, pos: [1, 2, 4], rot: 0, color: blue}
  - {id: b13, type: duplo_2x2, pos: [1, 6, 4], rot: 0, color: blue}
