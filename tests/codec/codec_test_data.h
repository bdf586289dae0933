// Deterministic synthetic inputs for the codec tests and the fuzz seed generator: grids that
// look like a room filling with smoke (a ceiling layer, a plume column, count noise) and
// particles on a random walk inside a room, with births and deaths.
#ifndef SMOKE_TESTS_CODEC_CODEC_TEST_DATA_H_
#define SMOKE_TESTS_CODEC_CODEC_TEST_DATA_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "codec/axis_box.h"
#include "codec/grid_codec.h"
#include "codec/particle_codec.h"

namespace smoke::codec::testing {

inline uint64_t SplitMix(uint64_t* state) {
  uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
inline double Uniform(uint64_t* state) {  // [0, 1)
  return static_cast<double>(SplitMix(state) >> 11) * (1.0 / 9007199254740992.0);
}

struct SyntheticGrid {
  int nx = 0;
  int ny = 0;
  int nz = 0;
  double cell_size_m = 0.125;
  std::vector<uint32_t> counts;
  GridInput input() const { return {nx, ny, nz, cell_size_m, counts}; }
};

// `t` moves the layer down by about a cell per 10 steps; `seed` picks the noise.
inline SyntheticGrid MakeGrid(int nx, int ny, int nz, int t, uint64_t seed) {
  SyntheticGrid g;
  g.nx = nx;
  g.ny = ny;
  g.nz = nz;
  g.counts.resize(static_cast<size_t>(nx) * ny * nz);
  uint64_t s = seed;
  const double layer = ny * 0.6 - 0.1 * t;
  size_t idx = 0;
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i, ++idx) {
        const double dx = i - nx / 2.0;
        const double dz = k - nz / 2.0;
        double lambda = j > layer ? 6.0 + 2.0 * (j - layer) : 0.0;
        if (dx * dx + dz * dz < 4.0) lambda += 40.0;  // the plume
        const double noise = (Uniform(&s) - 0.5) * 2.0 * std::sqrt(lambda + 1.0);
        g.counts[idx] = lambda > 0.0 ? static_cast<uint32_t>(std::max(0.0, std::floor(lambda + noise))) : 0;
      }
    }
  }
  return g;
}

struct SyntheticParticles {
  AxisBox bounds{{0.0, 0.0, 0.0}, {4.0, 3.0, 4.0}};
  std::vector<float> x, y, z, heat, soot_kg;
  std::vector<uint32_t> id;
  uint32_t next_id = 0;

  ParticleInput input(bool with_soot = false) const {
    ParticleInput in;
    in.bounds = bounds;
    in.x = x;
    in.y = y;
    in.z = z;
    in.heat = heat;
    in.id = id;
    if (with_soot) in.soot_kg = soot_kg;
    return in;
  }
  size_t size() const { return x.size(); }

  void Add(uint64_t* s) {
    x.push_back(static_cast<float>(bounds.min_m[0] + Uniform(s) * (bounds.max_m[0] - bounds.min_m[0])));
    y.push_back(static_cast<float>(bounds.min_m[1] + Uniform(s) * (bounds.max_m[1] - bounds.min_m[1])));
    z.push_back(static_cast<float>(bounds.min_m[2] + Uniform(s) * (bounds.max_m[2] - bounds.min_m[2])));
    heat.push_back(static_cast<float>(Uniform(s)));
    soot_kg.push_back(static_cast<float>(Uniform(s) * 1e-9));
    id.push_back(next_id++);
  }
  void Remove(size_t i) {  // swap with the last one, as solvers do
    for (auto* v : {&x, &y, &z, &heat, &soot_kg}) {
      (*v)[i] = v->back();
      v->pop_back();
    }
    id[i] = id.back();
    id.pop_back();
  }
};

inline SyntheticParticles MakeParticles(size_t n, uint64_t seed) {
  SyntheticParticles p;
  uint64_t s = seed;
  for (size_t i = 0; i < n; ++i) p.Add(&s);
  return p;
}

// A random walk of up to `step_m` per axis, heat decay, then `deaths` removals and `births`.
inline void Advance(SyntheticParticles* p, double step_m, size_t births, size_t deaths, uint64_t seed) {
  uint64_t s = seed;
  for (size_t i = 0; i < p->size(); ++i) {
    auto walk = [&](float v, size_t a) {
      const double moved = static_cast<double>(v) + (Uniform(&s) - 0.5) * 2.0 * step_m;
      return static_cast<float>(std::clamp(moved, p->bounds.min_m[a], p->bounds.max_m[a]));
    };
    p->x[i] = walk(p->x[i], 0);
    p->y[i] = walk(p->y[i], 1);
    p->z[i] = walk(p->z[i], 2);
    p->heat[i] *= 0.99f;
  }
  for (size_t d = 0; d < deaths && p->size() > 0; ++d) p->Remove(SplitMix(&s) % p->size());
  for (size_t b = 0; b < births; ++b) p->Add(&s);
}

// Counts as DecodedGrid::values holds them (floats, exact for these sizes).
inline std::vector<float> AsFloats(const std::vector<uint32_t>& counts) {
  return std::vector<float>(counts.begin(), counts.end());
}

}  // namespace smoke::codec::testing

#endif  // SMOKE_TESTS_CODEC_CODEC_TEST_DATA_H_
