%YAML:1.
-