"""The colour-models lab: the student's GLSL colour functions against colorsys and colour-science.

grid      the input grids (pure NumPy)
expected  the expected values, from the libraries
evaluate  the GL part: the grader's test shaders around colour.glsl
grade     checks, thresholds, the mistake catalogue, diagnoses and pictures

docs/colour-lab.md describes the method and the calibration of the thresholds.
"""
from .grade import grade_colour_checks

__all__ = ["grade_colour_checks"]
