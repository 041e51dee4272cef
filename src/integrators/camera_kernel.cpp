#include "integrators/camera_kernel.h"

#include <algorithm>

#include "integrators/path_tracer.h"
#include "integrators/simd_lanes.h"

namespace illum {

using namespace simd;
using namespace lanes;

namespace {

// Camera::generate(x + jitter, y + jitter, false), Camera::primary's arithmetic lane-parallel.
template <bool kAvx2>
ILLUM_SIMD_INLINE void cameraRaysBody(const Camera& cam, PathBatch& b, int count) {
  const float width = float(cam.width), height = float(cam.height);
  const V3 origin = splat3(cam.origin), forward = splat3(cam.forward);
  const V3 right = splat3(cam.right), up = splat3(cam.up);
  for (int start = 0; start < count; start += kWidth) {
    const int n = std::min(kWidth, count - start);
    vu seed, index, x, y;
    for (int k = 0; k < kWidth; ++k) {  // lanes past n repeat the last path (dropped)
      const size_t i = size_t(start + std::min(k, n - 1));
      seed[k] = b.seed[i];
      index[k] = b.sample[i];
      x[k] = b.px[i];
      y[k] = b.py[i];
    }
    vf jitter[4];
    sampleGroup<kAvx2>(seed, index, vu{}, 2, jitter);  // camera dimensions 0, 1: the box filter
    const vf px = __builtin_convertvector(x, vf) + jitter[0];
    const vf py = __builtin_convertvector(y, vf) + jitter[1];
    const vf sx = (2.0f * px / width - 1.0f) * cam.aspect;
    const vf sy = 1.0f - 2.0f * py / height;
    V3 o, d;
    if (cam.orthographic) {
      o = origin + right * (sx * cam.halfHeight) + up * (sy * cam.halfHeight);
      d = forward;
    } else {
      o = origin;
      d = normalize(forward + right * (sx * cam.tanHalfFovY) + up * (sy * cam.tanHalfFovY));
    }
    for (int k = 0; k < n; ++k) b.setRay(uint32_t(start + k), lane(o, k), lane(d, k));
  }
}

__attribute__((target("avx2"))) void cameraRaysAvx2(const Camera& cam, PathBatch& b, int count) {
  cameraRaysBody<true>(cam, b, count);
}
ILLUM_TARGET_AVX512 void cameraRaysAvx512(const Camera& cam, PathBatch& b, int count) {
  cameraRaysBody<true>(cam, b, count);
}
void cameraRaysBaseline(const Camera& cam, PathBatch& b, int count) {
  cameraRaysBody<false>(cam, b, count);
}

}  // namespace

void startCameraPaths(const RenderScene& scene, PathBatch& b, int count, uint8_t aovs) {
  kernelClone(cameraRaysAvx512, cameraRaysAvx2, cameraRaysBaseline)(scene.camera, b, count);
  resetPaths(scene, b, 0, uint32_t(count), aovs);
}

}  // namespace illum
