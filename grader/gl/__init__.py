"""The only package that talks to OpenGL (through moderngl)."""
