"""Input and output: strict schemas, YAML/CSV readers, result writers."""
