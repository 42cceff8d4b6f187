duration: 1
---
duration: 2
