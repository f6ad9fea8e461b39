name: t3_s2026_001
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 3, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [0, 6, 0], rot: 1, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [2, 8, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [2, 1, 0], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x2, pos: [6, 1, 0], rot: 0, color: yellow}
  - {id: b6, type: duplo_2x4, pos: [6, 4, 0], rot: 1, color: yellow}
  - {id: b7, type: duplo_2x4, pos: [5, 1, 1], rot: 1, color: yellow}
  - {id: b8, type: duplo_2x4, pos: [0, 6, 1], rot: 0, color: yellow}
  - {id: b9, type: duplo_2x2, pos: [6, 0, 2], rot: 0, color: yellow}
  - {id: b10, type: duplo_2x4, pos: [0, 7, 2], rot: 1, color: yellow}
  - {id: b11, type: duplo_2x4, pos: [3, 4, 2], rot: 1, color: yellow}
  - {id: b12, type: duplo_2x4, pos: [4, 3, 3], rot: 0, color: yellow}
