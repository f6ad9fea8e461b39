name: t3_s2026_006
baseplate: [12, 12]
bricks:
  - {id: b1, type: duplo_2x4, pos: [4, 1, 0], rot: 1, color: red}
  - {id: b2, type: duplo_2x4, pos: [0, 0, 0], rot: 0, color: green}
  - {id: b3, type: duplo_2x4, pos: [3, 5, 0], rot: 0, color: yellow}
  - {id: b4, type: duplo_2x2, pos: [3, 4, 1], rot: 0, color: green}
  - {id: b5, type: duplo_2x4, pos: [4, 2, 2], rot: 1, color: red}
