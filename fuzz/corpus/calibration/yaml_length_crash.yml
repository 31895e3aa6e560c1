3%YAML:1.
  d:%
  :