name: t4_s2026_005
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [0, 4, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [0, 8, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [1, 0, 1], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x2, pos: [1, 4, 1], rot: 0, color: yellow}
  - {id: b6, type: duplo_2x2, pos: [1, 8, 1], rot: 0, color: yellow}
  - {id: b7, type: duplo_2x2, pos: [1, 0, 2], rot: 0, color: yellow}
  - {id: b8, type: duplo_2x2, pos: [1, 4, 2], rot: 0, color: yellow}
  - {id: b9, type: duplo_2x2, pos: [1, 8, 2], rot: 0, color: yellow}
  - {id: b10, type: duplo_2x4, pos: [1, 1, 3], rot: 1, color: yellow}
  - {id: b11, type: duplo_2x4, pos: [1, 5, 3], rot: 1, color: yellow}
  - {id: b12, type: duplo_2x2, pos: [1, 1, 4], rot: 0, color: blue}
  - {id: b13, type: duplo_2x2, pos: [1, 5, 4], rot: 0, color: blue}
