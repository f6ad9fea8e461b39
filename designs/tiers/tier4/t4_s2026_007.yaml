name: t4_s2026_007
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x2, pos: [0, 2, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [4, 2, 0], rot: 0, color: blue}
  - {id: b5, type: duplo_2x4, pos: [1, 0, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [1, 2, 1], rot: 0, color: blue}
  - {id: b7, type: duplo_2x4, pos: [3, 0, 2], rot: 1, color: blue}
  - {id: b8, type: duplo_2x4, pos: [3, 0, 3], rot: 1, color: yellow}
