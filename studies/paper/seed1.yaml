simulate:
  seed: 1
