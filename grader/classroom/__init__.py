"""A class of submissions: safe unpacking, the SQLite store, batch runs, submission bundles."""
