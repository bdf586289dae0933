#include "server/sim/opening_flow.h"

#include <algorithm>
#include <limits>

namespace smoke::sim {
namespace {

// The squared distance from (x, y, z) to the centre of an opening's cells (m^2).
double DistanceSquared(const CellMap::OpeningGeometry& g, double h, float x, float y, float z) {
  const double cx = 0.5 * (g.first_cell.i + g.last_cell.i + 1) * h - static_cast<double>(x);
  const double cy = 0.5 * (g.first_cell.j + g.last_cell.j + 1) * h - static_cast<double>(y);
  const double cz = 0.5 * (g.first_cell.k + g.last_cell.k + 1) * h - static_cast<double>(z);
  return cx * cx + cy * cy + cz * cz;
}

}  // namespace

OpeningFlowMeter::OpeningFlowMeter(const CellMap& cells) : cells_(cells) {
  for (const CellMap::OpeningGeometry& g : cells.openings()) last_.push_back({g.name});
}

int OpeningFlowMeter::Crossed(int from, int to, float x, float y, float z, bool* forward) const {
  const std::vector<CellMap::OpeningGeometry>& openings = cells_.openings();
  const double h = cells_.cell_size_m();
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (size_t o = 0; o < openings.size(); ++o) {
    const CellMap::OpeningGeometry& g = openings[o];
    bool joins = false;
    bool ab = true;
    if (to < 0) {
      joins = !g.internal && g.space_a == from;
    } else if (g.internal) {
      joins = (g.space_a == from && g.space_b == to) || (g.space_a == to && g.space_b == from);
      ab = g.space_a == from;
    }
    if (!joins) continue;
    const double d2 = DistanceSquared(g, h, x, y, z);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = static_cast<int>(o);
      *forward = ab;
    }
  }
  return best;
}

std::vector<OpeningFlow> OpeningFlowMeter::Measure(const ParticleSet& particles, double time_s,
                                                   double soot_per_particle_kg) {
  const double interval_s = time_s - time_s_;
  if (has_reading_ && !(interval_s > 0.0)) return last_;  // the same instant again
  std::vector<Seen> now;
  now.reserve(particles.size());
  for (size_t p = 0; p < particles.size(); ++p) {
    const int space = cells_.SpaceOf(cells_.IndexOf(particles.x[p], particles.y[p], particles.z[p]));
    now.push_back({particles.id[p], space, particles.x[p], particles.y[p], particles.z[p]});
  }
  std::sort(now.begin(), now.end(), [](const Seen& a, const Seen& b) { return a.id < b.id; });

  std::vector<OpeningFlow> flows = last_;
  for (OpeningFlow& f : flows) f.out_particles = f.in_particles = 0;
  const auto count = [&](int opening, bool forward) {
    if (opening < 0) return;
    OpeningFlow& f = flows[static_cast<size_t>(opening)];
    ++(forward ? f.out_particles : f.in_particles);
  };
  // A particle of the previous reading that is gone left the room.
  const auto count_gone = [&](const Seen& gone) {
    bool forward = true;
    if (gone.space >= 0) count(Crossed(gone.space, -1, gone.x, gone.y, gone.z, &forward), forward);
  };
  // Merge the two readings by id.
  size_t a = 0;
  for (Seen& cur : now) {
    while (a < seen_.size() && seen_[a].id < cur.id) count_gone(seen_[a++]);
    if (a < seen_.size() && seen_[a].id == cur.id) {
      const Seen& before = seen_[a++];
      if (cur.space < 0) {
        cur.space = before.space;  // in an internal opening: still of the space it came from
      } else if (before.space >= 0 && before.space != cur.space) {
        bool forward = true;
        count(Crossed(before.space, cur.space, cur.x, cur.y, cur.z, &forward), forward);
      }
    }
  }
  for (; a < seen_.size(); ++a) count_gone(seen_[a]);

  if (has_reading_) {
    for (OpeningFlow& f : flows) {
      f.out_kg_per_s = static_cast<double>(f.out_particles) * soot_per_particle_kg / interval_s;
      f.in_kg_per_s = static_cast<double>(f.in_particles) * soot_per_particle_kg / interval_s;
    }
  }
  seen_ = std::move(now);
  time_s_ = time_s;
  has_reading_ = true;
  last_ = flows;
  return flows;
}

}  // namespace smoke::sim
