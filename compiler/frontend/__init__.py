"""Front end: scene text -> checked `Scene` (source -> parser -> ast -> check -> scene)."""
