name: t3_s2026_002
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [2, 4, 0], rot: 0, color: yellow}
  - {id: b2, type: duplo_2x2, pos: [1, 6, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [4, 5, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [5, 1, 0], rot: 1, color: blue}
  - {id: b5, type: duplo_2x4, pos: [1, 2, 0], rot: 0, color: red}
  - {id: b6, type: duplo_2x4, pos: [8, 4, 0], rot: 1, color: yellow}
  - {id: b7, type: duplo_2x2, pos: [2, 0, 0], rot: 0, color: red}
  - {id: b8, type: duplo_2x4, pos: [0, 3, 1], rot: 0, color: red}
  - {id: b9, type: duplo_2x2, pos: [3, 1, 1], rot: 0, color: green}
