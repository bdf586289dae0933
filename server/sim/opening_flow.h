// OpeningFlowMeter: the smoke that passes through each opening of a room, both ways, measured
// from the particles themselves between two readings. A particle whose space changed from a to
// b crossed the internal opening joining a and b (the one nearest to it when several do); one
// that is gone left through the opening to the outside of its last space nearest to where it
// was last seen. A particle in an internal opening's cells (in no space) keeps the space it came
// from until it is in the next one. Each crossing carries the soot a particle holds at the
// reading (the room's pool shared by the particles alive, docs/physics.md).
//
//   OpeningFlowMeter meter(sim->cells());
//   std::vector<OpeningFlow> flows = meter.Measure(particles, sim->time_s(), soot_per_particle);
//
// Directions: `out` is from an opening's space_a into its space_b (CellMap::OpeningGeometry;
// for an opening to the outside, out of the room), `in` the other way (never anything from the
// outside: the model carries no smoke there). A crossing and its return within one interval
// cancel out (the meter sees net moves), so readings every second or so are what it is made
// for. The first reading (and the first after a restore, which starts a new meter) has nothing
// to compare with and reads 0.
//
// Not thread-safe; cheap: a sort of the particle ids per reading.
#ifndef SMOKE_SERVER_SIM_OPENING_FLOW_H_
#define SMOKE_SERVER_SIM_OPENING_FLOW_H_

#include <cstdint>
#include <string>
#include <vector>

#include "server/sim/cell_map.h"
#include "server/sim/particle_set.h"

namespace smoke::sim {

struct OpeningFlow {
  std::string name;
  double out_kg_per_s = 0.0;
  double in_kg_per_s = 0.0;
  int64_t out_particles = 0;  // crossings since the previous reading
  int64_t in_particles = 0;
};

class OpeningFlowMeter {
 public:
  // `cells` is borrowed and must outlive the meter.
  explicit OpeningFlowMeter(const CellMap& cells);

  // The flows since the previous reading, one per CellMap::openings(), in that order. A reading
  // at the previous one's time repeats the previous rates.
  std::vector<OpeningFlow> Measure(const ParticleSet& particles, double time_s,
                                   double soot_per_particle_kg);

 private:
  struct Seen {
    uint32_t id;
    int space;  // -1: not yet in a space
    float x, y, z;
  };
  // The opening a particle at (x, y, z) crossed: internal from `from` into `to`, or to the
  // outside from `from` when `to` < 0; -1 when no opening joins them. Sets *forward when the
  // crossing runs from the opening's space_a to its space_b.
  int Crossed(int from, int to, float x, float y, float z, bool* forward) const;

  const CellMap& cells_;
  std::vector<Seen> seen_;  // the previous reading's particles, by id
  bool has_reading_ = false;
  double time_s_ = 0.0;
  std::vector<OpeningFlow> last_;
};

}  // namespace smoke::sim

#endif  // SMOKE_SERVER_SIM_OPENING_FLOW_H_
