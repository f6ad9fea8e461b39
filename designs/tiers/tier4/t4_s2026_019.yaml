name: t4_s2026_019
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [6, 0, 0], rot: 1, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [0, 0, 1], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [6, 0, 1], rot: 0, color: blue}
  - {id: b5, type: duplo_2x2, pos: [0, 2, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [4, 2, 1], rot: 0, color: blue}
  - {id: b7, type: duplo_2x4, pos: [2, 0, 2], rot: 0, color: blue}
  - {id: b8, type: duplo_2x4, pos: [2, 2, 2], rot: 0, color: blue}
  - {id: b9, type: duplo_2x4, pos: [2, 0, 3], rot: 1, color: red}
  - {id: b10, type: duplo_2x2, pos: [2, 1, 4], rot: 0, color: yellow}
