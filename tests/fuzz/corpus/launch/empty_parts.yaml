launch:
  parts: []
