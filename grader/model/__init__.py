"""Pure data model: frozen dataclasses with no GL and no file formats."""
