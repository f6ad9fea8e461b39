seed: 1
generator: scripts/make_train_structures.py
seeds: [1, 2, 3, 4]
excluded: the 48 structures of eval
operability: fingers + hand (PlannerConfig defaults)
press_n: 10.0
cases:
- file: stack_train_000.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 5]
      rot: 0
      color: white
- file: stack_train_001.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: white
- file: stack_train_002.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b1
    target:
      id: b5
      type: duplo_2x2
      pos: [0, 0, 1]
      rot: 0
      color: orange
- file: stack_train_003.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 4]
      rot: 0
      color: orange
- file: stack_train_004.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [10, 0, 1]
      rot: 0
      color: lime
- file: stack_train_005.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b4
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: green
- file: stack_train_006.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: white
- file: stack_train_007.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [1, 0, 9]
      rot: 0
      color: yellow
- file: stack_train_008.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: green
- file: stack_train_009.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b9
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: red
- file: stack_train_010.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 3]
      rot: 0
      color: white
- file: stack_train_011.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b9
      type: duplo_2x2
      pos: [1, 0, 5]
      rot: 0
      color: red
- file: stack_train_012.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [5, 0, 9]
      rot: 0
      color: yellow
- file: stack_train_013.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [3, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_train_000.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [6, 0, 4]
      rot: 0
      color: orange
- file: stack_offset_train_001.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: orange
- file: stack_offset_train_002.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 5]
      rot: 0
      color: azure
- file: stack_offset_train_003.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [1, 0, 5]
      rot: 0
      color: white
- file: stack_offset_train_004.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_train_005.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: lime
- file: stack_offset_train_006.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 3]
      rot: 0
      color: green
- file: stack_offset_train_007.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b1
    target:
      id: b5
      type: duplo_2x2
      pos: [4, 0, 1]
      rot: 0
      color: orange
- file: stack_offset_train_008.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 3]
      rot: 0
      color: azure
- file: stack_offset_train_009.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [8, 0, 3]
      rot: 0
      color: white
- file: stack_offset_train_010.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 7]
      rot: 0
      color: white
- file: stack_offset_train_011.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 6]
      rot: 0
      color: white
- file: stack_offset_train_012.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [3, 0, 9]
      rot: 0
      color: yellow
- file: beside_train_000.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [12, 0, 0]
      rot: 0
      color: white
- file: beside_train_001.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 4]
      rot: 0
      color: lime
- file: beside_train_002.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 5]
      rot: 0
      color: lime
- file: beside_train_003.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b1
    target:
      id: b3
      type: duplo_2x2
      pos: [2, 0, 0]
      rot: 0
      color: blue
- file: beside_train_004.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: green
- file: beside_train_005.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b5
      type: duplo_2x2
      pos: [6, 0, 0]
      rot: 0
      color: orange
- file: beside_train_006.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b5
    target:
      id: b8
      type: duplo_2x2
      pos: [7, 0, 2]
      rot: 0
      color: white
- file: beside_train_007.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b5
      type: duplo_2x2
      pos: [8, 0, 0]
      rot: 0
      color: orange
- file: beside_train_008.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 3]
      rot: 0
      color: azure
- file: beside_train_009.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [4, 0, 3]
      rot: 0
      color: orange
- file: beside_train_010.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b4
    target:
      id: b8
      type: duplo_2x2
      pos: [6, 0, 3]
      rot: 0
      color: white
- file: beside_train_011.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [5, 0, 4]
      rot: 0
      color: azure
- file: beside_train_012.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b6
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: azure
- file: beside_train_013.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [9, 0, 8]
      rot: 0
      color: yellow
- file: beside_train_014.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: green
- file: beside_train_015.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 2]
      rot: 0
      color: azure
- file: stack_train_014.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: white
- file: stack_train_015.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 1]
      rot: 0
      color: orange
- file: stack_train_016.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 6]
      rot: 0
      color: lime
- file: stack_train_017.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [7, 0, 4]
      rot: 0
      color: azure
- file: stack_train_018.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [0, 0, 2]
      rot: 0
      color: blue
- file: stack_train_019.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [0, 0, 7]
      rot: 0
      color: white
- file: stack_train_020.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b9
      type: duplo_2x2
      pos: [4, 0, 6]
      rot: 0
      color: red
- file: stack_train_021.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [5, 0, 4]
      rot: 0
      color: lime
- file: stack_train_022.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [4, 0, 3]
      rot: 0
      color: green
- file: stack_train_023.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b10
      type: duplo_2x2
      pos: [1, 0, 7]
      rot: 0
      color: yellow
- file: stack_train_024.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [2, 0, 4]
      rot: 0
      color: orange
- file: stack_train_025.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [0, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_train_013.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b8
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: white
- file: stack_offset_train_014.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 4]
      rot: 0
      color: orange
- file: stack_offset_train_015.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 1]
      rot: 0
      color: orange
- file: stack_offset_train_016.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 3]
      rot: 0
      color: lime
- file: stack_offset_train_017.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [7, 0, 4]
      rot: 0
      color: orange
- file: stack_offset_train_018.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [3, 0, 5]
      rot: 0
      color: lime
- file: stack_offset_train_019.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [8, 0, 3]
      rot: 0
      color: orange
- file: stack_offset_train_020.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b10
      type: duplo_2x2
      pos: [7, 0, 3]
      rot: 0
      color: yellow
- file: stack_offset_train_021.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [7, 0, 5]
      rot: 0
      color: azure
- file: stack_offset_train_022.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [7, 0, 5]
      rot: 0
      color: azure
- file: stack_offset_train_023.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [5, 0, 5]
      rot: 0
      color: azure
- file: stack_offset_train_024.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: lime
- file: stack_offset_train_025.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: white
- file: beside_train_016.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [6, 0, 6]
      rot: 0
      color: white
- file: beside_train_017.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [10, 0, 0]
      rot: 0
      color: azure
- file: beside_train_018.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: green
- file: beside_train_019.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [5, 0, 2]
      rot: 0
      color: lime
- file: beside_train_020.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [14, 0, 0]
      rot: 0
      color: azure
- file: beside_train_021.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 1]
      rot: 0
      color: lime
- file: beside_train_022.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [3, 0, 1]
      rot: 0
      color: green
- file: beside_train_023.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [5, 0, 4]
      rot: 0
      color: azure
- file: beside_train_024.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: orange
- file: beside_train_025.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 0]
      rot: 0
      color: orange
- file: beside_train_026.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [3, 0, 5]
      rot: 0
      color: white
- file: beside_train_027.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [7, 0, 2]
      rot: 0
      color: lime
- file: beside_train_028.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b10
      type: duplo_2x2
      pos: [5, 0, 7]
      rot: 0
      color: yellow
- file: beside_train_029.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b4
      type: duplo_2x2
      pos: [6, 0, 0]
      rot: 0
      color: green
- file: stack_train_026.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [2, 0, 2]
      rot: 0
      color: lime
- file: stack_train_027.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [3, 0, 3]
      rot: 0
      color: orange
- file: stack_train_028.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [3, 0, 6]
      rot: 0
      color: lime
- file: stack_train_029.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [2, 0, 4]
      rot: 0
      color: white
- file: stack_train_030.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [2, 0, 3]
      rot: 0
      color: green
- file: stack_train_031.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 5]
      rot: 0
      color: azure
- file: stack_train_032.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b2
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 2]
      rot: 0
      color: azure
- file: stack_train_033.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [1, 0, 9]
      rot: 0
      color: yellow
- file: stack_train_034.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b8
    target:
      id: b9
      type: duplo_2x2
      pos: [2, 0, 6]
      rot: 0
      color: red
- file: stack_train_035.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: lime
- file: stack_train_036.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [2, 0, 7]
      rot: 0
      color: white
- file: stack_train_037.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [4, 0, 6]
      rot: 0
      color: white
- file: stack_train_038.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [2, 0, 4]
      rot: 0
      color: orange
- file: stack_train_039.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [5, 0, 9]
      rot: 0
      color: yellow
- file: stack_offset_train_026.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 5]
      rot: 0
      color: azure
- file: stack_offset_train_027.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [6, 0, 4]
      rot: 0
      color: orange
- file: stack_offset_train_028.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 4]
      rot: 0
      color: lime
- file: stack_offset_train_029.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b3
      type: duplo_2x2
      pos: [2, 0, 2]
      rot: 0
      color: blue
- file: stack_offset_train_030.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b6
      type: duplo_2x2
      pos: [3, 0, 3]
      rot: 0
      color: azure
- file: stack_offset_train_031.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [8, 0, 2]
      rot: 0
      color: lime
- file: stack_offset_train_032.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [5, 0, 7]
      rot: 0
      color: yellow
- file: stack_offset_train_033.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [3, 0, 9]
      rot: 0
      color: yellow
- file: stack_offset_train_034.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b7
      type: duplo_2x2
      pos: [2, 0, 3]
      rot: 0
      color: lime
- file: stack_offset_train_035.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b10
      type: duplo_2x2
      pos: [1, 0, 4]
      rot: 0
      color: yellow
- file: beside_train_030.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b5
      type: duplo_2x2
      pos: [4, 0, 1]
      rot: 0
      color: orange
- file: beside_train_031.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [2, 0, 5]
      rot: 0
      color: lime
- file: beside_train_032.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: azure
- file: beside_train_033.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b6
      type: duplo_2x2
      pos: [5, 0, 2]
      rot: 0
      color: azure
- file: beside_train_034.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [6, 0, 4]
      rot: 0
      color: azure
- file: beside_train_035.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b6
      type: duplo_2x2
      pos: [8, 0, 1]
      rot: 0
      color: azure
- file: beside_train_036.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b6
      type: duplo_2x2
      pos: [9, 0, 0]
      rot: 0
      color: azure
- file: beside_train_037.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b7
      type: duplo_2x2
      pos: [6, 0, 4]
      rot: 0
      color: lime
- file: beside_train_038.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [7, 0, 5]
      rot: 0
      color: yellow
- file: beside_train_039.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b9
      type: duplo_2x2
      pos: [8, 0, 7]
      rot: 0
      color: red
- file: beside_train_040.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: green
- file: stack_train_040.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b4
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: lime
- file: stack_train_041.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [4, 0, 3]
      rot: 0
      color: lime
- file: stack_train_042.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b3
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: azure
- file: stack_train_043.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b7
      type: duplo_2x2
      pos: [3, 0, 4]
      rot: 0
      color: lime
- file: stack_train_044.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 4]
      rot: 0
      color: azure
- file: stack_train_045.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [6, 0, 6]
      rot: 0
      color: white
- file: stack_train_046.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 1, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [5, 0, 6]
      rot: 0
      color: lime
- file: stack_train_047.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b9
      type: duplo_2x2
      pos: [4, 0, 8]
      rot: 0
      color: red
- file: stack_train_048.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [5, 0, 9]
      rot: 0
      color: yellow
- file: stack_train_049.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b8
      type: duplo_2x2
      pos: [9, 0, 1]
      rot: 0
      color: white
- file: stack_train_050.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [8, 0, 3]
      rot: 0
      color: azure
- file: stack_train_051.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b5
      type: duplo_2x2
      pos: [3, 0, 2]
      rot: 0
      color: orange
- file: stack_train_052.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b9
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: red
- file: stack_train_053.yaml
  skill: stack
  split: train
  tau: [0, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [4, 0, 8]
      rot: 0
      color: yellow
- file: stack_offset_train_036.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b8
      type: duplo_2x2
      pos: [4, 0, 3]
      rot: 0
      color: white
- file: stack_offset_train_037.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [10, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_train_038.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [5, 0, 2]
      rot: 0
      color: orange
- file: stack_offset_train_039.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b4
      type: duplo_2x2
      pos: [6, 0, 2]
      rot: 0
      color: green
- file: stack_offset_train_040.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [2, 0, 4]
      rot: 0
      color: white
- file: stack_offset_train_041.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 5]
      rot: 0
      color: white
- file: stack_offset_train_042.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b7
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: white
- file: stack_offset_train_043.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b5
    target:
      id: b6
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: azure
- file: stack_offset_train_044.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b6
      type: duplo_2x2
      pos: [1, 0, 3]
      rot: 0
      color: azure
- file: stack_offset_train_045.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b8
    target:
      id: b9
      type: duplo_2x2
      pos: [8, 0, 4]
      rot: 0
      color: red
- file: stack_offset_train_046.yaml
  skill: stack_offset
  split: train
  tau: [1, 0, 1, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [6, 0, 8]
      rot: 0
      color: yellow
- file: beside_train_041.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: green
- file: beside_train_042.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b8
      type: duplo_2x2
      pos: [4, 0, 2]
      rot: 0
      color: white
- file: beside_train_043.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b4
      type: duplo_2x2
      pos: [7, 0, 0]
      rot: 0
      color: green
- file: beside_train_044.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b4
    target:
      id: b5
      type: duplo_2x2
      pos: [9, 0, 0]
      rot: 0
      color: orange
- file: beside_train_045.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b2
    target:
      id: b6
      type: duplo_2x2
      pos: [4, 0, 1]
      rot: 0
      color: azure
- file: beside_train_046.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b3
    target:
      id: b7
      type: duplo_2x2
      pos: [8, 0, 0]
      rot: 0
      color: lime
- file: beside_train_047.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b9
    target:
      id: b10
      type: duplo_2x2
      pos: [6, 0, 8]
      rot: 0
      color: yellow
- file: beside_train_048.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b4
    target:
      id: b8
      type: duplo_2x2
      pos: [5, 0, 3]
      rot: 0
      color: white
- file: beside_train_049.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b1
    target:
      id: b5
      type: duplo_2x2
      pos: [4, 0, 0]
      rot: 0
      color: orange
- file: beside_train_050.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b7
      type: duplo_2x2
      pos: [5, 0, 5]
      rot: 0
      color: lime
- file: beside_train_051.yaml
  skill: beside
  split: train
  tau: [2, 0, 0, 0, 0, 0]
  next:
    reference: b6
    target:
      id: b10
      type: duplo_2x2
      pos: [14, 0, 0]
      rot: 0
      color: yellow
- file: beside_train_052.yaml
  skill: beside
  split: train
  tau: [4, 0, 0, 0, 1, 0]
  next:
    reference: b3
    target:
      id: b8
      type: duplo_2x2
      pos: [7, 0, 1]
      rot: 0
      color: white
