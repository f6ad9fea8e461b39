name: t3_s2026_012
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [2, 7, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x4, pos: [4, 4, 0], rot: 1, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [0, 5, 0], rot: 1, color: blue}
  - {id: b4, type: duplo_2x2, pos: [3, 2, 0], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x4, pos: [2, 3, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [2, 0, 2], rot: 1, color: blue}
  - {id: b7, type: duplo_2x2, pos: [4, 2, 2], rot: 0, color: blue}
  - {id: b8, type: duplo_2x2, pos: [5, 2, 3], rot: 0, color: blue}
  - {id: b9, type: duplo_2x4, pos: [3, 3, 3], rot: 1, color: green}
  - {id: b10, type: duplo_2x4, pos: [3, 5, 4], rot: 0, color: yellow}
