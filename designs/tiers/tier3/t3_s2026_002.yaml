name: t3_s2026_002
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [3, 5, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x4, pos: [7, 4, 0], rot: 1, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [7, 3, 1], rot: 0, color: red}
  - {id: b4, type: duplo_2x4, pos: [4, 6, 1], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [0, 6, 1], rot: 0, color: yellow}
  - {id: b6, type: duplo_2x4, pos: [5, 3, 2], rot: 0, color: red}
  - {id: b7, type: duplo_2x4, pos: [2, 3, 3], rot: 0, color: yellow}
  - {id: b8, type: duplo_2x2, pos: [7, 3, 3], rot: 0, color: red}
  - {id: b9, type: duplo_2x4, pos: [6, 0, 4], rot: 1, color: blue}
