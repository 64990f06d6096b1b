"""evaluate: the request and its outputs, scenes, the stages of the pipeline, the --fail-on
gates, the exact refinement and spot check of fast answers."""
