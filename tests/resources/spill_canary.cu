// Canary for check_resources.cmake: writing a local array at run-time indices forces it into
// local memory (a stack frame). The check must report this kernel, or the check is broken.
__global__ void spillCanary(const float* in, const int* index, int n, float* out) {
  float a[64];
#pragma unroll
  for (int k = 0; k < 64; ++k) a[k] = in[k];
  for (int r = 0; r < n; ++r) a[index[r] & 63] += in[r];
  *out = a[index[n] & 63];
}
