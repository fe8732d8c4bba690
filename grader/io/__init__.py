"""Files -> model: scenes, meshes, labs, images."""
