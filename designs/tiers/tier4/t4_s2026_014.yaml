name: t4_s2026_014
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [0, 0, 0], rot: 1, color: green}
  - {id: b2, type: duplo_2x4, pos: [0, 4, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [4, 4, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x4, pos: [2, 0, 0], rot: 0, color: yellow}
  - {id: b5, type: duplo_2x4, pos: [1, 1, 1], rot: 1, color: yellow}
  - {id: b6, type: duplo_2x4, pos: [3, 1, 1], rot: 1, color: blue}
  - {id: b7, type: duplo_2x2, pos: [2, 2, 2], rot: 0, color: red}
