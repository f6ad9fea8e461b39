name: t3_s2026_007
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [1, 3, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [3, 0, 0], rot: 1, color: yellow}
  - {id: b3, type: duplo_2x4, pos: [3, 0, 1], rot: 1, color: red}
  - {id: b4, type: duplo_2x4, pos: [0, 4, 1], rot: 0, color: blue}
  - {id: b5, type: duplo_2x2, pos: [0, 6, 1], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [0, 3, 2], rot: 1, color: yellow}
  - {id: b7, type: duplo_2x4, pos: [2, 2, 2], rot: 1, color: red}
  - {id: b8, type: duplo_2x2, pos: [4, 2, 2], rot: 0, color: green}
  - {id: b9, type: duplo_2x2, pos: [1, 3, 3], rot: 0, color: red}
