name: t3_s2026_005
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [2, 3, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [2, 1, 0], rot: 0, color: yellow}
  - {id: b3, type: duplo_2x2, pos: [1, 3, 1], rot: 0, color: green}
  - {id: b4, type: duplo_2x4, pos: [3, 3, 1], rot: 1, color: green}
  - {id: b5, type: duplo_2x4, pos: [2, 1, 2], rot: 1, color: blue}
  - {id: b6, type: duplo_2x2, pos: [4, 6, 2], rot: 0, color: blue}
  - {id: b7, type: duplo_2x4, pos: [0, 0, 3], rot: 0, color: green}
