name: t3_s2026_016
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [5, 4, 0], rot: 0, color: red}
  - {id: b2, type: duplo_2x2, pos: [1, 1, 0], rot: 0, color: red}
  - {id: b3, type: duplo_2x4, pos: [3, 2, 0], rot: 1, color: green}
  - {id: b4, type: duplo_2x4, pos: [7, 5, 0], rot: 0, color: red}
  - {id: b5, type: duplo_2x4, pos: [1, 6, 0], rot: 0, color: blue}
  - {id: b6, type: duplo_2x4, pos: [7, 3, 0], rot: 0, color: red}
  - {id: b7, type: duplo_2x2, pos: [0, 2, 1], rot: 0, color: red}
  - {id: b8, type: duplo_2x4, pos: [10, 3, 1], rot: 1, color: yellow}
  - {id: b9, type: duplo_2x2, pos: [3, 3, 1], rot: 0, color: blue}
  - {id: b10, type: duplo_2x2, pos: [7, 6, 1], rot: 0, color: green}
  - {id: b11, type: duplo_2x4, pos: [1, 0, 1], rot: 0, color: green}
