experiment: {runs: 2}
---
experiment: {runs: 3}
