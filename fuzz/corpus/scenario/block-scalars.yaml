description: |
  two
  lines
name: >-
  folded
  name
