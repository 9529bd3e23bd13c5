# Demos and benchmarks.
