"exp\nx": 1
