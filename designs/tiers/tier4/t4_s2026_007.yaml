name: t4_s2026_007
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 5, 0], rot: 0, color: blue}
  - {id: b2, type: duplo_2x2, pos: [0, 7, 0], rot: 0, color: blue}
  - {id: b3, type: duplo_2x2, pos: [4, 5, 0], rot: 0, color: blue}
  - {id: b4, type: duplo_2x2, pos: [4, 7, 0], rot: 0, color: blue}
  - {id: b5, type: duplo_2x4, pos: [1, 5, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [1, 7, 1], rot: 0, color: blue}
  - {id: b7, type: duplo_2x4, pos: [3, 5, 2], rot: 1, color: blue}
  - {id: b8, type: duplo_2x4, pos: [3, 5, 3], rot: 1, color: yellow}
