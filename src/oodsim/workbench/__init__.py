"""The knowledge engineer's workbench: `oodsim rules check|list`, `oodsim console`, rule tracing."""
