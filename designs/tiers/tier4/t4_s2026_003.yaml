name: t4_s2026_003
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: blue}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 0], rot: 1, color: blue}
  - {id: b3, type: duplo_2x4, pos: [1, 0, 1], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [1, 2, 1], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [3, 0, 2], rot: 0, color: yellow}
  - {id: b6, type: duplo_2x2, pos: [3, 2, 2], rot: 0, color: yellow}
  - {id: b7, type: duplo_2x4, pos: [1, 0, 2], rot: 1, color: green}
  - {id: b8, type: duplo_2x2, pos: [1, 1, 3], rot: 0, color: green}
