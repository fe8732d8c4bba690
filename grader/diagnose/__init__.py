"""The mistake catalogue (data) and matching a student's picture against it."""
