base: ../../../configs/paper.yaml
seeds:
- 1
- 2
- 3
set:
  numerics.kernel_mode: serial
  breakage.relaxation: expand
