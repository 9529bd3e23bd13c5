# CUDA kernels (reduction kernels for now).
