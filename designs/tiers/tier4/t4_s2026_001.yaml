name: t4_s2026_001
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: green}
  - {id: b2, type: duplo_2x2, pos: [4, 0, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: green}
  - {id: b4, type: duplo_2x2, pos: [4, 0, 1], rot: 0, color: green}
  - {id: b5, type: duplo_2x2, pos: [0, 0, 2], rot: 0, color: green}
  - {id: b6, type: duplo_2x2, pos: [4, 0, 2], rot: 0, color: green}
  - {id: b7, type: duplo_2x4, pos: [1, 0, 3], rot: 0, color: yellow}
  - {id: b8, type: duplo_2x2, pos: [1, 0, 4], rot: 0, color: blue}
