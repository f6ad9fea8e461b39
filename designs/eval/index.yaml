seed: 0
generator: scripts/make_eval_set.py
operability: fingers + hand (PlannerConfig defaults)
press_n: 10.0
cases:
- file: stack_seen_00.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 7]
      rot: 0
      color: white
- file: stack_seen_01.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b6
      type: duplo_2x2
      pos: [6, 0, 1]
      rot: 0
      color: azure
- file: stack_seen_02.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 7]
      rot: 0
      color: white
- file: stack_seen_03.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b8
      type: duplo_2x2
      pos: [9, 0, 1]
      rot: 0
      color: white
- file: stack_seen_04.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 4]
      rot: 0
      color: azure
- file: stack_seen_05.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [2, 0, 2]
      rot: 0
      color: blue
- file: stack_seen_06.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [1, 0, 3]
      rot: 0
      color: orange
- file: stack_seen_07.yaml
  skill: stack
  split: seen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [6, 0, 1]
      rot: 0
      color: blue
- file: stack_unseen_00.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [0, 0, 5]
      rot: 0
      color: azure
- file: stack_unseen_01.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b10
      type: duplo_2x2
      pos: [7, 0, 3]
      rot: 0
      color: yellow
- file: stack_unseen_02.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: lime
- file: stack_unseen_03.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b9
      type: duplo_2x2
      pos: [6, 0, 7]
      rot: 0
      color: red
- file: stack_unseen_04.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [4, 0, 7]
      rot: 0
      color: white
- file: stack_unseen_05.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [7, 0, 4]
      rot: 0
      color: lime
- file: stack_unseen_06.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b10
      type: duplo_2x2
      pos: [4, 0, 5]
      rot: 0
      color: yellow
- file: stack_unseen_07.yaml
  skill: stack
  split: unseen
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [1, 0, 7]
      rot: 0
      color: white
- file: stack_offset_seen_00.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 3]
      rot: 0
      color: lime
- file: stack_offset_seen_01.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 7]
      rot: 0
      color: white
- file: stack_offset_seen_02.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_seen_03.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: white
- file: stack_offset_seen_04.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 7]
      rot: 0
      color: white
- file: stack_offset_seen_05.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: green
- file: stack_offset_seen_06.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_seen_07.yaml
  skill: stack_offset
  split: seen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: blue
- file: stack_offset_unseen_00.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [6, 0, 7]
      rot: 0
      color: white
- file: stack_offset_unseen_01.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [1, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_unseen_02.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [9, 0, 1]
      rot: 0
      color: orange
- file: stack_offset_unseen_03.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [8, 0, 5]
      rot: 0
      color: yellow
- file: stack_offset_unseen_04.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [5, 0, 9]
      rot: 0
      color: yellow
- file: stack_offset_unseen_05.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: lime
- file: stack_offset_unseen_06.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 7]
      rot: 0
      color: white
- file: stack_offset_unseen_07.yaml
  skill: stack_offset
  split: unseen
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 5]
      rot: 0
      color: azure
- file: beside_seen_00.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b1
    target:
      id: b4
      type: duplo_2x2
      pos: [3, 0, 0]
      rot: 0
      color: green
- file: beside_seen_01.yaml
  skill: beside
  split: seen
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b3
      type: duplo_2x2
      pos: [6, 0, 0]
      rot: 0
      color: blue
- file: beside_seen_02.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b6
      type: duplo_2x2
      pos: [8, 0, 0]
      rot: 0
      color: azure
- file: beside_seen_03.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b7
      type: duplo_2x2
      pos: [8, 0, 0]
      rot: 0
      color: lime
- file: beside_seen_04.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 5]
      rot: 0
      color: white
- file: beside_seen_05.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [9, 0, 0]
      rot: 0
      color: green
- file: beside_seen_06.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [2, 0, 1]
      rot: 0
      color: lime
- file: beside_seen_07.yaml
  skill: beside
  split: seen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 5]
      rot: 0
      color: lime
- file: beside_unseen_00.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b5
      type: duplo_2x2
      pos: [2, 0, 1]
      rot: 0
      color: orange
- file: beside_unseen_01.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: lime
- file: beside_unseen_02.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [8, 0, 6]
      rot: 0
      color: white
- file: beside_unseen_03.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b10
      type: duplo_2x2
      pos: [9, 0, 7]
      rot: 0
      color: yellow
- file: beside_unseen_04.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b9
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: red
- file: beside_unseen_05.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b7
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: lime
- file: beside_unseen_06.yaml
  skill: beside
  split: unseen
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [8, 0, 2]
      rot: 0
      color: lime
- file: beside_unseen_07.yaml
  skill: beside
  split: unseen
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [7, 0, 2]
      rot: 0
      color: azure
