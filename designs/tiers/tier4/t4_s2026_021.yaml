name: t4_s2026_021
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: blue}
  - {id: b2, type: duplo_2x4, pos: [4, 0, 0], rot: 1, color: green}
  - {id: b3, type: duplo_2x4, pos: [0, 0, 1], rot: 1, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [4, 0, 1], rot: 1, color: green}
  - {id: b5, type: duplo_2x4, pos: [1, 0, 2], rot: 0, color: yellow}
  - {id: b6, type: duplo_2x4, pos: [1, 2, 2], rot: 0, color: yellow}
  - {id: b7, type: duplo_2x2, pos: [1, 0, 3], rot: 0, color: red}
  - {id: b8, type: duplo_2x2, pos: [1, 2, 3], rot: 0, color: blue}
