"""glgrade: a headless autograder for GLSL lighting and colour labs."""

__version__ = "0.1.0"
