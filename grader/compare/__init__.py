"""Pure NumPy: the float64 oracle, masks, metrics and tolerances."""
