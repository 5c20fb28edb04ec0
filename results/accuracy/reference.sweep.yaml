base: ../configs/paper.yaml
seeds:
- 1
- 2
- 3
set: {}
