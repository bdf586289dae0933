// ParticleSet: particles as parallel arrays (structure of arrays), the exchange format between
// the emitter, the solvers and their readers. Positions in metres in the room frame; heat in
// [0, 1] (1 at birth); id is the particle's emission serial number, unique within a room.
#ifndef SMOKE_SERVER_SIM_PARTICLE_SET_H_
#define SMOKE_SERVER_SIM_PARTICLE_SET_H_

#include <cstddef>
#include <cstdint>
#include <vector>

namespace smoke::sim {

struct ParticleSet {
  std::vector<float> x;
  std::vector<float> y;
  std::vector<float> z;
  std::vector<float> heat;
  std::vector<uint32_t> id;

  size_t size() const { return x.size(); }
  bool empty() const { return x.empty(); }
  void clear() {
    x.clear();
    y.clear();
    z.clear();
    heat.clear();
    id.clear();
  }
  void reserve(size_t n) {
    x.reserve(n);
    y.reserve(n);
    z.reserve(n);
    heat.reserve(n);
    id.reserve(n);
  }
  void push_back(float px, float py, float pz, float h, uint32_t pid) {
    x.push_back(px);
    y.push_back(py);
    z.push_back(pz);
    heat.push_back(h);
    id.push_back(pid);
  }
  void Append(const ParticleSet& other) {
    x.insert(x.end(), other.x.begin(), other.x.end());
    y.insert(y.end(), other.y.begin(), other.y.end());
    z.insert(z.end(), other.z.begin(), other.z.end());
    heat.insert(heat.end(), other.heat.begin(), other.heat.end());
    id.insert(id.end(), other.id.begin(), other.id.end());
  }
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_PARTICLE_SET_H_
